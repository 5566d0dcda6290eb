// The derivative of a uniformly sampled series by central differences, one-sided at the ends:
//   dx_t = (x_{t+1} - x_{t-1}) / (2 dt),  dx_0 = (x_1 - x_0) / dt,  dx_{n-1} = (x_{n-1} - x_{n-2}) / dt.
// A series of fewer than two samples has derivative 0.
#pragma once

#include <algorithm>
#include <vector>

namespace aida {

inline void CentralDifference(const std::vector<double>& x, double dt_s, std::vector<double>& dx) {
  const int n = static_cast<int>(x.size());
  dx.assign(n, 0.0);
  if (n < 2) return;
  for (int t = 0; t < n; ++t) {
    const int a = std::max(0, t - 1), b = std::min(n - 1, t + 1);
    dx[t] = (x[b] - x[a]) / (dt_s * (b - a));
  }
}

}  // namespace aida
