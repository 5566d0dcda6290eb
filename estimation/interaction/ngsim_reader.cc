#include "interaction/ngsim_reader.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <map>
#include <sstream>

#include "core/delimited_text.h"
#include "core/error.h"

namespace aida::interaction {
namespace {

// The columns we read, in the original form's order (their 0-based positions there).
enum Field { kVehicleId, kFrameId, kLocalX, kLocalY, kLength, kWidth, kClass, kLaneId, kPreceding, kNumFields };
constexpr std::array<const char*, kNumFields> kNames = {"Vehicle_ID", "Frame_ID", "Local_X", "Local_Y", "v_Length",
                                                         "v_Width",    "v_Class",  "Lane_ID", "Preceding"};
constexpr std::array<int, kNumFields> kOriginalColumn = {0, 1, 4, 5, 8, 9, 10, 13, 14};
constexpr int kOriginalColumns = 18;

NgsimRow ParseRow(const std::array<std::string_view, kNumFields>& f, const std::string& source, long line) {
  NgsimRow r;
  r.line = line;
  r.vehicle_id = IntegerField(f[kVehicleId], source, line, kNames[kVehicleId]);
  r.frame_id = IntegerField(f[kFrameId], source, line, kNames[kFrameId]);
  r.local_x_ft = NumberField(f[kLocalX], source, line, kNames[kLocalX]);
  r.local_y_ft = NumberField(f[kLocalY], source, line, kNames[kLocalY]);
  r.length_ft = NumberField(f[kLength], source, line, kNames[kLength]);
  r.width_ft = NumberField(f[kWidth], source, line, kNames[kWidth]);
  r.v_class = IntegerField(f[kClass], source, line, kNames[kClass]);
  r.lane_id = IntegerField(f[kLaneId], source, line, kNames[kLaneId]);
  r.preceding = IntegerField(f[kPreceding], source, line, kNames[kPreceding]);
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
  LineReader lines(text);
  std::string_view line;
  if (!lines.Next(line)) throw InputError({source, 0, ""}, "empty file");
  std::array<int, kNumFields> column{};
  int location_column = -1;
  std::size_t num_columns = kOriginalColumns;
  std::map<std::string, int> location_index;
  if (Lower(Trim(line)).rfind("vehicle_id", 0) == 0) {
    file.csv = true;
    const std::vector<std::string_view> header = SplitFields(line);
    num_columns = header.size();
    const std::vector<std::size_t> found = FindColumns(header, std::vector<const char*>(kNames.begin(), kNames.end()), source, 1);
    for (int k = 0; k < kNumFields; ++k) column[k] = static_cast<int>(found[k]);
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (Lower(header[c]) == "location") location_column = static_cast<int>(c);
    }
    if (!lines.Next(line)) line = {};
  } else {
    column = kOriginalColumn;
    file.locations = {"ngsim"};
  }
  do {
    if (Trim(line).empty()) continue;
    const std::vector<std::string_view> fields = file.csv ? SplitFields(line) : SplitWhitespace(line);
    if (fields.size() != num_columns) {
      throw InputError({source, lines.number(), "row"}, "has " + std::to_string(fields.size()) + " fields, expected " + std::to_string(num_columns));
    }
    std::array<std::string_view, kNumFields> f;
    for (int k = 0; k < kNumFields; ++k) f[k] = fields[column[k]];
    NgsimRow r = ParseRow(f, source, lines.number());
    if (location_column >= 0) {
      const std::string name = Lower(fields[location_column]);
      const auto [it, added] = location_index.try_emplace(name, static_cast<int>(file.locations.size()));
      if (added) file.locations.push_back(name);
      r.location = it->second;
    } else if (file.locations.empty()) {
      file.locations = {"ngsim"};
    }
    file.rows.push_back(r);
  } while (lines.Next(line));
  if (file.rows.empty()) throw InputError({source, lines.number(), ""}, "no trajectory rows");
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
