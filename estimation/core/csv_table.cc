#include "core/csv_table.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace aida {
namespace {

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    fields.push_back(line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos) return fields;
    begin = comma + 1;
  }
}

}  // namespace

CsvTable CsvTable::Read(const std::filesystem::path& path) {
  CsvTable table;
  table.source_ = path.string();
  std::istringstream in(ReadWholeFile(path));
  std::string line;
  long line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> fields = SplitFields(line);
    if (table.header_.empty()) {
      table.header_ = std::move(fields);
      continue;
    }
    if (fields.size() != table.header_.size()) {
      throw InputError({table.source_, line_number, ""}, "has " + std::to_string(fields.size()) + " fields, the header has " +
                                                             std::to_string(table.header_.size()));
    }
    table.rows_.push_back(std::move(fields));
    table.row_lines_.push_back(line_number);
  }
  if (table.header_.empty()) throw InputError({table.source_, 0, ""}, "is empty (no header line)");
  return table;
}

std::size_t CsvTable::Column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return i;
  }
  throw InputError({source_, 1, name}, "missing column");
}

double CsvTable::Number(std::size_t row, std::size_t column, bool allow_non_finite) const {
  const std::string& text = rows_[row][column];
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  const InputLocation where{source_, row_lines_[row], header_[column]};
  if (text.empty() || end != text.c_str() + text.size()) throw InputError(where, "'" + text + "' is not a number");
  if (!allow_non_finite && !std::isfinite(value)) throw InputError(where, "'" + text + "' is not finite");
  return value;
}

}  // namespace aida
