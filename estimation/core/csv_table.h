// A small reader for the project's own comma-separated result files (evaluation and inspection outputs:
// a header line, then unquoted fields). Not for INTERACTION tracks (interaction/track_csv.h validates those).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace aida {

class CsvTable {
 public:
  // Reads `path`; throws InputError naming the file and line when it cannot be read, has no header, or a row
  // has another number of fields than the header.
  static CsvTable Read(const std::filesystem::path& path);

  std::size_t num_rows() const { return rows_.size(); }
  const std::vector<std::string>& header() const { return header_; }
  // Index of column `name`; throws InputError naming the file and field when it is missing.
  std::size_t Column(const std::string& name) const;
  const std::string& Text(std::size_t row, std::size_t column) const { return rows_[row][column]; }
  // Field as a number; throws InputError naming file, line and field when it is not one (NaN/inf are
  // accepted only when `allow_non_finite`).
  double Number(std::size_t row, std::size_t column, bool allow_non_finite = false) const;

 private:
  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<long> row_lines_;  // 1-based line of each row in the file
};

}  // namespace aida
