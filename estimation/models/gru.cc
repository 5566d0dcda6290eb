#include "models/gru.h"
#include "core/random.h"

#include <random>

namespace aida::models {

template <typename S>
MatrixX<S> GruStepBackward(const GruLayout& L, const S* theta, const MatrixX<S>& x, const Eigen::Matrix<S, Eigen::Dynamic, 1>& mask,
                           const GruStepCache<S>& cache, const MatrixX<S>& dh_next, S* gradient) {
  using RowVector = Eigen::Matrix<S, 1, Eigen::Dynamic>;
  const int H = L.hidden_size();
  const Eigen::Index B = dh_next.rows();
  const auto& r = cache.r;
  const auto& z = cache.z;
  const auto& n = cache.n;
  // Live rows go through the cell; masked rows (mask 0) pass their gradient straight to h. Training
  // batches have every row live (their episodes are sorted by length), so the mask is applied only when
  // it has a zero.
  const bool all_live = mask.isOnes();
  MatrixX<S> masked;
  if (!all_live) masked = mask.asDiagonal() * dh_next;
  const MatrixX<S>& d_live = all_live ? dh_next : masked;
  // h' = (1 - z) n + z h, n = tanh(a_n + r c_n): each gate's pre-activation gradient in one pass,
  //   da_n = d (1 - z)(1 - n^2),  da_z = d (h - n) z (1 - z),  da_r = da_n c_n r (1 - r),
  // and dc = [da_r, da_z, da_n r].
  MatrixX<S> da(B, 3 * H), dc(B, 3 * H);
  da.rightCols(H) = (d_live.array() * (S(1) - z.array()) * (S(1) - n.array().square())).matrix();
  da.middleCols(H, H) = (d_live.array() * (cache.h_prev.array() - n.array()) * z.array() * (S(1) - z.array())).matrix();
  da.leftCols(H) = (da.rightCols(H).array() * cache.c_n.array() * r.array() * (S(1) - r.array())).matrix();
  dc.leftCols(2 * H) = da.leftCols(2 * H);
  dc.rightCols(H) = da.rightCols(H).cwiseProduct(r);
  Eigen::Map<MatrixX<S>> gw_i(gradient + L.w_i(), L.input_size(), 3 * H), gw_h(gradient + L.w_h(), H, 3 * H);
  Eigen::Map<RowVector> gb_i(gradient + L.b_i(), 3 * H), gb_h(gradient + L.b_h(), 3 * H);
  gw_i.noalias() += x.transpose() * da;
  gw_h.noalias() += cache.h_prev.transpose() * dc;
  gb_i += da.colwise().sum();
  gb_h += dc.colwise().sum();
  MatrixX<S> dh = d_live.cwiseProduct(z);
  if (!all_live) dh += (Eigen::Matrix<S, Eigen::Dynamic, 1>::Ones(B) - mask).asDiagonal() * dh_next;
  const Eigen::Map<const MatrixX<S>> w_h(theta + L.w_h(), H, 3 * H);
  dh.noalias() += dc * w_h.transpose();
  return dh;
}

template MatrixX<double> GruStepBackward<double>(const GruLayout&, const double*, const MatrixX<double>&, const Eigen::VectorXd&,
                                                 const GruStepCache<double>&, const MatrixX<double>&, double*);
template MatrixX<float> GruStepBackward<float>(const GruLayout&, const float*, const MatrixX<float>&, const Eigen::VectorXf&,
                                               const GruStepCache<float>&, const MatrixX<float>&, float*);

Eigen::VectorXd InitialiseGru(const GruLayout& layout, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double limit = 1.0 / std::sqrt(static_cast<double>(layout.hidden_size()));
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(layout.num_parameters());
  for (Eigen::Index k = 0; k < layout.h0(); ++k) {
    theta[k] = limit * (2.0 * Uniform01(rng) - 1.0);
  }
  return theta;
}

}  // namespace aida::models
