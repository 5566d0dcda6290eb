// Strict, locale-independent number parsing for user input: the whole text is one finite number
// (std::from_chars: no leading space or '+', no hex), or there is no value.
#pragma once

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

namespace aida {

// The whole text as one number, NaN and infinities included.
inline std::optional<double> ParseNumber(std::string_view text) {
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

inline std::optional<double> ParseFiniteNumber(std::string_view text) {
  const std::optional<double> value = ParseNumber(text);
  if (!value || !std::isfinite(*value)) return std::nullopt;
  return value;
}

}  // namespace aida
