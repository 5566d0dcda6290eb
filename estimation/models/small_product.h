// y = M x or y += M x for the small square matrices of the AIDA belief filter (S x S, S = 10..30): its
// prediction p = T[a]^T b and that prediction's adjoint, once per step and episode in training and once
// per step and vehicle in the closed loop. At S = 20 Eigen's general matrix-vector product spends more on
// set-up than on the 400 multiply-adds. With S fixed at compile time (the paper's 10, 20, 30) the
// accumulators stay in registers, in two interleaved sets so that each chain of dependent multiply-adds is
// half as long; with S = Eigen::Dynamic the same sums run as a loop over the columns. Either way every
// element is a plain sum over the columns in a fixed order, so results do not depend on the vector width.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <type_traits>

namespace aida::models {

// y (+)= M x for column-major n x n `m`; S = n or Eigen::Dynamic. `x` and `y` must not overlap.
template <int S, bool add>
void SquareProduct(const double* __restrict m, const double* __restrict x, double* __restrict y, Eigen::Index n) {
  if constexpr (S == Eigen::Dynamic) {
    if (!add) std::fill(y, y + n, 0.0);
    for (Eigen::Index c = 0; c < n; ++c, m += n) {
      const double xc = x[c];
      for (Eigen::Index r = 0; r < n; ++r) y[r] += m[r] * xc;
    }
  } else {
    double even[S] = {}, odd[S] = {};
    for (int c = 0; c + 1 < S; c += 2) {
      for (int r = 0; r < S; ++r) even[r] += m[c * S + r] * x[c];
      for (int r = 0; r < S; ++r) odd[r] += m[(c + 1) * S + r] * x[c + 1];
    }
    if constexpr (S % 2 == 1) {
      for (int r = 0; r < S; ++r) even[r] += m[(S - 1) * S + r] * x[S - 1];
    }
    for (int r = 0; r < S; ++r) y[r] = (add ? y[r] : 0.0) + (even[r] + odd[r]);
  }
}

// Runs `f(std::integral_constant<int, S>)` with the number of states as a compile-time constant when it is
// one of the paper's (10, 20, 30), else with Eigen::Dynamic.
template <typename F>
void WithStateCount(Eigen::Index num_states, F&& f) {
  switch (num_states) {
    case 10: return f(std::integral_constant<int, 10>());
    case 20: return f(std::integral_constant<int, 20>());
    case 30: return f(std::integral_constant<int, 30>());
    default: return f(std::integral_constant<int, Eigen::Dynamic>());
  }
}

// y (+)= M x for a square `m`, dispatching on its size (for one product; loops dispatch once, outside).
template <bool add>
void SquareProduct(const Eigen::MatrixXd& m, const double* x, double* y) {
  WithStateCount(m.rows(), [&](auto s) { SquareProduct<decltype(s)::value, add>(m.data(), x, y, m.rows()); });
}

}  // namespace aida::models
