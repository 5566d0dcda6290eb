// Reading delimited text datasets (the converters' NGSIM and highD files): lines of a whole file in
// memory, fields split on commas or whitespace, columns found by header name, and numbers parsed
// strictly, every failure an InputError naming file, line and field.
#pragma once

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/number_text.h"

namespace aida {

inline std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Without the blanks and line ends around it.
inline std::string_view Trim(std::string_view s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

// Fields between `separator`s, each trimmed.
inline std::vector<std::string_view> SplitFields(std::string_view line, char separator = ',') {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == separator) {
      out.push_back(Trim(line.substr(start, i - start)));
      start = i + 1;
    }
  }
  return out;
}

// Fields separated by runs of whitespace.
inline std::vector<std::string_view> SplitWhitespace(std::string_view line) {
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

// The lines of a text, numbered from 1.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}
  bool Next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
    line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  long number() const { return number_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  long number_ = 0;
};

// The position of each of `names` in `header` (case-insensitive); InputError naming the first missing one.
inline std::vector<std::size_t> FindColumns(const std::vector<std::string_view>& header, const std::vector<const char*>& names,
                                            const std::string& source, long line) {
  std::vector<std::size_t> columns;
  for (const char* name : names) {
    const auto it = std::find_if(header.begin(), header.end(), [&](std::string_view h) { return Lower(h) == Lower(name); });
    if (it == header.end()) throw InputError({source, line, name}, "missing column");
    columns.push_back(static_cast<std::size_t>(it - header.begin()));
  }
  return columns;
}

inline double NumberField(std::string_view text, const std::string& source, long line, const std::string& field) {
  const std::optional<double> value = ParseNumber(text);
  if (!value) throw InputError({source, line, field}, "not a number: '" + std::string(text) + "'");
  if (!std::isfinite(*value)) throw InputError({source, line, field}, "value must be finite");
  return *value;
}

inline int IntegerField(std::string_view text, const std::string& source, long line, const std::string& field) {
  const double v = NumberField(text, source, line, field);
  if (v != std::floor(v) || std::abs(v) > 2e9) throw InputError({source, line, field}, "not an integer: '" + std::string(text) + "'");
  return static_cast<int>(v);
}

}  // namespace aida
