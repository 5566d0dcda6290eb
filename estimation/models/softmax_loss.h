// Categorical negative log-likelihood of discrete actions from logits (rows = samples):
//   L = -(1/N) sum_i w_i log softmax(z_i)[a_i],   dL/dz_i = (w_i / N) (softmax(z_i) - e_{a_i}),
// stabilised by subtracting each row's maximum. Rows with weight 0 are masked (padding).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace aida::models {

template <typename T>
T SoftmaxNll(const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& logits, const std::vector<int>& actions,
             const std::vector<double>& weights, double normaliser) {
  using std::exp;
  using std::log;
  T total = T(0);
  for (Eigen::Index i = 0; i < logits.rows(); ++i) {
    if (weights[i] == 0) continue;
    const T max = logits.row(i).maxCoeff();
    T sum = T(0);
    for (Eigen::Index k = 0; k < logits.cols(); ++k) sum += exp(logits(i, k) - max);
    total += T(weights[i]) * (max + log(sum) - logits(i, actions[i]));
  }
  return total / T(normaliser);
}

// Gradient of SoftmaxNll with respect to the logits.
inline Eigen::MatrixXd SoftmaxNllGradient(const Eigen::MatrixXd& logits, const std::vector<int>& actions,
                                          const std::vector<double>& weights, double normaliser) {
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(logits.rows(), logits.cols());
  for (Eigen::Index i = 0; i < logits.rows(); ++i) {
    if (weights[i] == 0) continue;
    const Eigen::RowVectorXd e = (logits.row(i).array() - logits.row(i).maxCoeff()).exp();
    g.row(i) = (weights[i] / normaliser) * e / e.sum();
    g(i, actions[i]) -= weights[i] / normaliser;
  }
  return g;
}

// SoftmaxNll and its gradient in one pass (double or float logits; the loss is accumulated in double): the
// exponentials are computed once, vectorised over the whole column-major logits matrix. Returns the loss
// and writes dL/dz to `gradient`.
template <typename S>
double SoftmaxNllWithGradient(const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& logits, const std::vector<int>& actions,
                              const std::vector<double>& weights, double normaliser,
                              Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& gradient) {
  const Eigen::Matrix<S, Eigen::Dynamic, 1> row_max = logits.rowwise().maxCoeff();
  gradient = (logits.colwise() - row_max).array().exp().matrix();
  const Eigen::Matrix<S, Eigen::Dynamic, 1> row_sum = gradient.rowwise().sum();
  double total = 0;
  for (Eigen::Index i = 0; i < logits.rows(); ++i) {
    const double w = weights[i] / normaliser;
    gradient.row(i) *= static_cast<S>(w / row_sum[i]);
    if (weights[i] == 0) continue;
    total += weights[i] * (row_max[i] + std::log(static_cast<double>(row_sum[i])) - logits(i, actions[i]));
    gradient(i, actions[i]) -= static_cast<S>(w);
  }
  return total / normaliser;
}

}  // namespace aida::models
