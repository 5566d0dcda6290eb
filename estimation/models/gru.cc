#include "models/gru.h"
#include "core/random.h"

#include <random>

namespace aida::models {

template <typename S>
MatrixX<S> GruStepBackward(const GruLayout& L, const S* theta, const MatrixX<S>& x, const Eigen::Matrix<S, Eigen::Dynamic, 1>& mask,
                           const GruStepCache<S>& cache, const MatrixX<S>& dh_next, S* gradient) {
  using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using RowVector = Eigen::Matrix<S, 1, Eigen::Dynamic>;
  const int H = L.hidden_size();
  const Eigen::Index B = dh_next.rows();
  // Masked rows pass their gradient straight to h; live rows go through the cell.
  const MatrixX<S> d_live = mask.asDiagonal() * dh_next;
  MatrixX<S> dh = (Vector::Ones(B) - mask).asDiagonal() * dh_next;
  const auto& r = cache.r;
  const auto& z = cache.z;
  const auto& n = cache.n;
  // h' = (1 - z) n + z h
  const MatrixX<S> dn = d_live.cwiseProduct(MatrixX<S>::Ones(B, H) - z);
  const MatrixX<S> dz = d_live.cwiseProduct(cache.h_prev - n);
  dh += d_live.cwiseProduct(z);
  // n = tanh(a_n + r c_n)
  const MatrixX<S> d_pre_n = dn.cwiseProduct(MatrixX<S>::Ones(B, H) - n.cwiseProduct(n));
  const MatrixX<S> dr = d_pre_n.cwiseProduct(cache.c_n);
  MatrixX<S> da(B, 3 * H), dc(B, 3 * H);
  da.leftCols(H) = dr.cwiseProduct(r).cwiseProduct(MatrixX<S>::Ones(B, H) - r);
  da.middleCols(H, H) = dz.cwiseProduct(z).cwiseProduct(MatrixX<S>::Ones(B, H) - z);
  da.rightCols(H) = d_pre_n;
  dc.leftCols(2 * H) = da.leftCols(2 * H);
  dc.rightCols(H) = d_pre_n.cwiseProduct(r);
  Eigen::Map<MatrixX<S>> gw_i(gradient + L.w_i(), L.input_size(), 3 * H), gw_h(gradient + L.w_h(), H, 3 * H);
  Eigen::Map<RowVector> gb_i(gradient + L.b_i(), 3 * H), gb_h(gradient + L.b_h(), 3 * H);
  gw_i.noalias() += x.transpose() * da;
  gw_h.noalias() += cache.h_prev.transpose() * dc;
  gb_i += da.colwise().sum();
  gb_h += dc.colwise().sum();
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
