#include "interaction/band_limited_resampling.h"

#include <cmath>
#include <stdexcept>

namespace aida::interaction {
namespace {

// sinc(2 f_c tau) w(tau / T) with the Blackman window; 0 outside |tau| <= T.
double Kernel(double tau_s, const ResamplingFilter& f) {
  if (std::abs(tau_s) >= f.half_width_s) return 0.0;
  const double u = 2.0 * f.cutoff_hz * tau_s;
  const double sinc = u == 0.0 ? 1.0 : std::sin(M_PI * u) / (M_PI * u);
  const double r = tau_s / f.half_width_s;  // -1..1
  const double window = 0.42 + 0.5 * std::cos(M_PI * r) + 0.08 * std::cos(2.0 * M_PI * r);
  return sinc * window;
}

// x at any integer index, the ends extended by odd reflection (repeated for indices further out).
double Extended(const std::vector<double>& x, long n) {
  const long last = static_cast<long>(x.size()) - 1;
  if (last == 0) return x[0];
  if (n < 0) return 2.0 * x[0] - Extended(x, -n);
  if (n > last) return 2.0 * x[last] - Extended(x, 2 * last - n);
  return x[n];
}

}  // namespace

std::vector<double> ResampleBandLimited(const std::vector<double>& x, double in_rate_hz, double first_s, double out_rate_hz, int count,
                                        const ResamplingFilter& filter) {
  if (x.empty()) throw std::invalid_argument("resampling an empty signal");
  if (!(in_rate_hz > 0) || !(out_rate_hz > 0) || !(filter.cutoff_hz > 0) || !(filter.half_width_s > 0)) {
    throw std::invalid_argument("resampling rates and filter must be positive");
  }
  const double duration_s = static_cast<double>(x.size() - 1) / in_rate_hz;
  const double last_s = first_s + (count - 1) / out_rate_hz;
  constexpr double kSlack_s = 1e-9;
  if (count > 0 && (first_s < -kSlack_s || last_s > duration_s + kSlack_s)) {
    throw std::invalid_argument("resampling outside the signal");
  }
  const long reach = static_cast<long>(std::ceil(filter.half_width_s * in_rate_hz));
  std::vector<double> y(count > 0 ? count : 0);
  for (int k = 0; k < count; ++k) {
    const double t_s = first_s + k / out_rate_hz;
    const long centre = std::lround(t_s * in_rate_hz);
    double sum = 0, weights = 0;
    for (long n = centre - reach; n <= centre + reach; ++n) {
      const double w = Kernel(t_s - static_cast<double>(n) / in_rate_hz, filter);
      if (w == 0.0) continue;
      sum += w * Extended(x, n);
      weights += w;
    }
    y[k] = sum / weights;
  }
  return y;
}

}  // namespace aida::interaction
