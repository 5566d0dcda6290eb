// Observation model O(o|s) of the active inference agent (paper Sec. V-A, appendix "AIDA Implementation";
// DESIGN.md sec. 4): a Gaussian per state on the z-scored observation, optionally composed with one shared
// affine autoregressive flow. The flow (MADE, Germain et al. 2015) is oriented for density evaluation in one
// network pass:
//   x_i = (o_i - m_i(o_<i)) exp(-alpha_i(o_<i)),   log O(o|s) = log N(x; mu_s, L_s L_s^T) - sum_i alpha_i(o),
// the second term being log |det dx/do| of the triangular Jacobian. Templated on the scalar.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "models/aida_layout.h"
#include "models/efe.h"
#include "models/mlp.h"

namespace aida::models {

inline constexpr double kLog2Pi = 1.8378770664093454836;

// Cholesky factor of covariance block `block` (see AidaLayout): L_ii = exp(eta_i), strictly lower entries
// as stored, zero above the diagonal (and below it for diagonal covariance).
template <typename T>
MatrixX<T> CholeskyFactor(const AidaLayout& layout, const T* theta, int block) {
  using std::exp;
  const int D = layout.obs_dim;
  const T* p = theta + layout.cholesky_offset() + static_cast<Eigen::Index>(block) * layout.cholesky_block_size();
  MatrixX<T> l = MatrixX<T>::Zero(D, D);
  for (int i = 0; i < D; ++i) l(i, i) = exp(p[i]);
  if (layout.covariance == CovarianceType::kDiagonal) return l;
  int k = D;
  for (int i = 1; i < D; ++i) {
    for (int j = 0; j < i; ++j) l(i, j) = p[k++];
  }
  return l;
}

// log N(x; mu, L L^T) = -D/2 log(2 pi) - sum_i log L_ii - |z|^2 / 2,  z = L^{-1} (x - mu) by forward
// substitution.
template <typename T>
T GaussianLogDensity(const MatrixX<T>& l, const VectorX<T>& mu, const VectorX<T>& x) {
  using std::log;
  const Eigen::Index D = mu.size();
  VectorX<T> z(D);
  T log_density = T(-0.5 * kLog2Pi * static_cast<double>(D));
  for (Eigen::Index i = 0; i < D; ++i) {
    T r = x[i] - mu[i];
    for (Eigen::Index j = 0; j < i; ++j) r -= l(i, j) * z[j];
    z[i] = r / l(i, i);
    log_density -= log(l(i, i)) + T(0.5) * z[i] * z[i];
  }
  return log_density;
}

// Differential entropy (nats) of N(mu, L L^T): D/2 log(2 pi e) + sum_i log L_ii.
template <typename T>
T GaussianEntropy(const MatrixX<T>& l) {
  using std::log;
  T h = T(0.5 * (kLog2Pi + 1.0) * static_cast<double>(l.rows()));
  for (Eigen::Index i = 0; i < l.rows(); ++i) h += log(l(i, i));
  return h;
}

// MADE connectivity as a 0/1 value per flow parameter (biases 1). Degrees: input i has degree i + 1, hidden
// unit k degree k mod (D - 1) + 1, output i (both m_i and alpha_i) degree i + 1; a hidden unit sees units of
// lower or equal degree, an output only hidden units of strictly lower degree, so m_i and alpha_i depend on
// o_<i alone.
inline Eigen::VectorXd MadeMask(const AidaLayout& layout) {
  const MlpLayout flow = layout.flow_layout();
  const int D = layout.obs_dim;
  Eigen::VectorXd mask = Eigen::VectorXd::Ones(flow.num_parameters());
  auto hidden_degree = [&](int k) { return D > 1 ? k % (D - 1) + 1 : 0; };
  auto set_weights = [&](int l, auto connected) {
    const int n_in = flow.sizes()[l], n_out = flow.sizes()[l + 1];
    for (int o = 0; o < n_out; ++o) {
      for (int i = 0; i < n_in; ++i) mask[flow.weight_offset(l) + static_cast<Eigen::Index>(o) * n_in + i] = connected(i, o) ? 1.0 : 0.0;
    }
  };
  set_weights(0, [&](int i, int o) { return D > 1 && hidden_degree(o) >= i + 1; });
  set_weights(1, [&](int i, int o) { return hidden_degree(o) >= hidden_degree(i); });
  set_weights(2, [&](int i, int o) { return D > 1 && o % D + 1 > hidden_degree(i); });
  return mask;
}

// Flow of one observation: writes x and returns log |det dx/do| = -sum_i alpha_i. `masked_flow` holds the
// flow parameters multiplied by MadeMask.
template <typename T>
T FlowForward(const AidaLayout& layout, const T* masked_flow, const VectorX<T>& o, VectorX<T>& x) {
  using std::exp;
  const int D = layout.obs_dim;
  MatrixX<T> out;
  MlpForward<T>(layout.flow_layout(), masked_flow, MatrixX<T>(o.transpose()), out);
  x.resize(D);
  T log_det = T(0);
  for (int i = 0; i < D; ++i) {
    x[i] = (o[i] - out(0, i)) * exp(-out(0, D + i));
    log_det -= out(0, D + i);
  }
  return log_det;
}

}  // namespace aida::models
