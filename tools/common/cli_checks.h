// CLI11 validators for the numeric options of the project's programs. They see the text the user typed,
// so they refuse what CLI11's own range checks let through: NaN and inf (every comparison with NaN is
// false), a negative number for an unsigned option ("-1" would wrap to 2^64 - 1), and fractions like 2.5
// for a count. A refused value is a usage error (exit 2) before any work.
#pragma once

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

namespace aida::cli_checks {

namespace detail {

// The value of `text` when all of it is one finite number.
inline bool ParseFinite(const std::string& text, double& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  value = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size() && std::isfinite(value);
}

inline std::string Describe(double lo, double hi) {
  const auto bound = [](double v) { return v == std::floor(v) && std::abs(v) < 1e15 ? std::to_string(static_cast<long long>(v)) : std::to_string(v); };
  if (hi == std::numeric_limits<double>::infinity()) return ">= " + bound(lo);
  return "in [" + bound(lo) + ", " + bound(hi) + "]";
}

}  // namespace detail

// A finite number in [lo, hi] (hi may be infinity: no upper bound).
inline CLI::Validator FiniteIn(double lo, double hi = std::numeric_limits<double>::infinity()) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0;
        if (!detail::ParseFinite(text, v)) return "'" + text + "' is not a finite number";
        if (v < lo || v > hi) return "'" + text + "' must be " + detail::Describe(lo, hi);
        return {};
      },
      "FINITE " + detail::Describe(lo, hi));
}

// A finite number > 0.
inline CLI::Validator FinitePositive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        if (!detail::ParseFinite(text, v)) return "'" + text + "' is not a finite number";
        if (!(v > 0)) return "'" + text + "' must be > 0";
        return {};
      },
      "FINITE > 0");
}

// A fraction in [0, 1) (1 would leave nothing on the other side).
inline CLI::Validator FractionBelowOne() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        if (!detail::ParseFinite(text, v)) return "'" + text + "' is not a finite number";
        if (v < 0 || v >= 1) return "'" + text + "' must be in [0, 1)";
        return {};
      },
      "FRACTION [0, 1)");
}

// A whole number in [lo, hi], written without a fraction or exponent.
inline CLI::Validator IntegerIn(long long lo, long long hi = std::numeric_limits<long long>::max()) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        if (text.empty()) return "an integer is needed";
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (errno != 0 || end != text.c_str() + text.size()) return "'" + text + "' is not an integer";
        if (v < lo || v > hi) return "'" + text + "' must be " + detail::Describe(static_cast<double>(lo), hi == std::numeric_limits<long long>::max() ? std::numeric_limits<double>::infinity() : static_cast<double>(hi));
        return {};
      },
      "INTEGER");
}

// A seed: a whole number >= 0 (unsigned options would wrap a negative one).
inline CLI::Validator Seed() { return IntegerIn(0); }

}  // namespace aida::cli_checks
