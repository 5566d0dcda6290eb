#include "interaction/ngsim_reader.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"

namespace aida::interaction {
namespace {

// The columns we read, in the original form's order (their 0-based positions there).
enum Field { kVehicleId, kFrameId, kLocalX, kLocalY, kLength, kWidth, kClass, kLaneId, kPreceding, kNumFields };
constexpr std::array<const char*, kNumFields> kNames = {"Vehicle_ID", "Frame_ID", "Local_X", "Local_Y", "v_Length",
                                                         "v_Width",    "v_Class",  "Lane_ID", "Preceding"};
constexpr std::array<int, kNumFields> kOriginalColumn = {0, 1, 4, 5, 8, 9, 10, 13, 14};
constexpr int kOriginalColumns = 18;

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> SplitComma(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',') {
      out.push_back(Trim(line.substr(start, i - start)));
      start = i + 1;
    }
  }
  return out;
}

std::vector<std::string_view> SplitWhitespace(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

double Number(std::string_view text, const std::string& source, long line, const char* field) {
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    throw InputError({source, line, field}, "not a number: '" + std::string(text) + "'");
  }
  if (!std::isfinite(value)) throw InputError({source, line, field}, "value must be finite");
  return value;
}

int Integer(std::string_view text, const std::string& source, long line, const char* field) {
  const double v = Number(text, source, line, field);
  if (v != std::floor(v) || std::abs(v) > 2e9) throw InputError({source, line, field}, "not an integer: '" + std::string(text) + "'");
  return static_cast<int>(v);
}

NgsimRow ParseRow(const std::array<std::string_view, kNumFields>& f, const std::string& source, long line) {
  NgsimRow r;
  r.line = line;
  r.vehicle_id = Integer(f[kVehicleId], source, line, kNames[kVehicleId]);
  r.frame_id = Integer(f[kFrameId], source, line, kNames[kFrameId]);
  r.local_x_ft = Number(f[kLocalX], source, line, kNames[kLocalX]);
  r.local_y_ft = Number(f[kLocalY], source, line, kNames[kLocalY]);
  r.length_ft = Number(f[kLength], source, line, kNames[kLength]);
  r.width_ft = Number(f[kWidth], source, line, kNames[kWidth]);
  r.v_class = Integer(f[kClass], source, line, kNames[kClass]);
  r.lane_id = Integer(f[kLaneId], source, line, kNames[kLaneId]);
  r.preceding = Integer(f[kPreceding], source, line, kNames[kPreceding]);
  if (r.vehicle_id < 0) throw InputError({source, line, kNames[kVehicleId]}, "must be >= 0");
  if (r.frame_id < 0) throw InputError({source, line, kNames[kFrameId]}, "must be >= 0");
  if (r.lane_id < 1) throw InputError({source, line, kNames[kLaneId]}, "must be >= 1");
  if (r.length_ft <= 0) throw InputError({source, line, kNames[kLength]}, "must be > 0");
  if (r.width_ft <= 0) throw InputError({source, line, kNames[kWidth]}, "must be > 0");
  return r;
}

}  // namespace

NgsimFile ParseNgsim(std::string_view text, const std::string& source) {
  NgsimFile file;
  file.source = source;
  std::size_t pos = 0;
  long line_number = 0;
  const auto next_line = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    return true;
  };
  std::string_view line;
  if (!next_line(line)) throw InputError({source, 0, ""}, "empty file");
  std::array<int, kNumFields> column{};
  int location_column = -1;
  std::size_t num_columns = kOriginalColumns;
  std::map<std::string, int> location_index;
  if (Lower(Trim(line)).rfind("vehicle_id", 0) == 0) {
    file.csv = true;
    const std::vector<std::string_view> header = SplitComma(line);
    num_columns = header.size();
    for (int k = 0; k < kNumFields; ++k) {
      const auto it = std::find_if(header.begin(), header.end(), [&](std::string_view h) { return Lower(h) == Lower(kNames[k]); });
      if (it == header.end()) throw InputError({source, 1, kNames[k]}, "missing column");
      column[k] = static_cast<int>(it - header.begin());
    }
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (Lower(header[c]) == "location") location_column = static_cast<int>(c);
    }
    if (!next_line(line)) line = {};
  } else {
    column = kOriginalColumn;
    file.locations = {"ngsim"};
  }
  do {
    if (Trim(line).empty()) continue;
    const std::vector<std::string_view> fields = file.csv ? SplitComma(line) : SplitWhitespace(line);
    if (fields.size() != num_columns) {
      throw InputError({source, line_number, "row"}, "has " + std::to_string(fields.size()) + " fields, expected " + std::to_string(num_columns));
    }
    std::array<std::string_view, kNumFields> f;
    for (int k = 0; k < kNumFields; ++k) f[k] = fields[column[k]];
    NgsimRow r = ParseRow(f, source, line_number);
    if (location_column >= 0) {
      const std::string name = Lower(fields[location_column]);
      const auto [it, added] = location_index.try_emplace(name, static_cast<int>(file.locations.size()));
      if (added) file.locations.push_back(name);
      r.location = it->second;
    } else if (file.locations.empty()) {
      file.locations = {"ngsim"};
    }
    file.rows.push_back(r);
  } while (next_line(line));
  if (file.rows.empty()) throw InputError({source, line_number, ""}, "no trajectory rows");
  return file;
}

NgsimFile ReadNgsim(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path.string(), 0, ""}, "cannot open");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return ParseNgsim(buffer.str(), path.string());
}

}  // namespace aida::interaction
