#include "evaluation/statistics.h"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/error.h"

namespace aida::evaluation {

double Mean(const std::vector<double>& values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double Median(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = values.size(), mid = n / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (n % 2 == 1) return upper;
  return 0.5 * (*std::max_element(values.begin(), values.begin() + mid) + upper);
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(h);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(lo), values.end());
  const double x_lo = values[lo];
  if (lo + 1 == values.size()) return x_lo;
  const double x_hi = *std::min_element(values.begin() + static_cast<std::ptrdiff_t>(lo) + 1, values.end());
  return x_lo + (h - static_cast<double>(lo)) * (x_hi - x_lo);
}

namespace {

struct Moments {
  double mean = 0, variance = 0;  // unbiased
  double n = 0;
};

Moments MomentsOf(const std::vector<double>& x) {
  Moments m;
  m.n = static_cast<double>(x.size());
  m.mean = Mean(x);
  double ss = 0;
  for (double v : x) ss += (v - m.mean) * (v - m.mean);
  m.variance = ss / (m.n - 1);
  return m;
}

}  // namespace

double StandardDeviation(const std::vector<double>& values) {
  if (values.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(MomentsOf(values).variance);
}

double InterquartileMean(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const std::size_t cut = values.size() / 4;  // floor(0.25 n), as scipy's trim_mean
  return Mean(std::vector<double>(values.begin() + static_cast<std::ptrdiff_t>(cut), values.end() - static_cast<std::ptrdiff_t>(cut)));
}

WelchResult WelchTTest(const std::vector<double>& a, const std::vector<double>& b) {
  AIDA_ASSERT(a.size() >= 2 && b.size() >= 2, "Welch's t-test needs two values per sample");
  const Moments ma = MomentsOf(a), mb = MomentsOf(b);
  const double va = ma.variance / ma.n, vb = mb.variance / mb.n, se2 = va + vb;
  WelchResult r;
  if (se2 == 0) {
    r.t = ma.mean == mb.mean ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), ma.mean - mb.mean);
    r.degrees_of_freedom = ma.n + mb.n - 2;
    r.p_two_sided = ma.mean == mb.mean ? 1.0 : 0.0;
    return r;
  }
  r.t = (ma.mean - mb.mean) / std::sqrt(se2);
  // Welch-Satterthwaite: df = (va + vb)^2 / (va^2 / (n_a - 1) + vb^2 / (n_b - 1)).
  r.degrees_of_freedom = se2 * se2 / (va * va / (ma.n - 1) + vb * vb / (mb.n - 1));
  const boost::math::students_t distribution(r.degrees_of_freedom);
  r.p_two_sided = 2 * boost::math::cdf(boost::math::complement(distribution, std::abs(r.t)));
  return r;
}

}  // namespace aida::evaluation
