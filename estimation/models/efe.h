// Expected free energy reward of the active inference agent (paper Sec. IV, DESIGN.md sec. 4):
//   r(s,a) = -EFE(s,a) = -[ KL(T[a](.|s) || P~) + sum_s' T[a](s'|s) H(O(.|s')) ]
//          = -[ risk + ambiguity ],
// risk = sum_s' T log(T / P~), ambiguity = expected entropy of the next observation. The appendix writes
// "r = EFE"; that is a sign slip: the agent maximises r, so it must seek low risk (preferred states) and low
// ambiguity. Templated on the scalar (double, ceres::Jet).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "models/mlp.h"

namespace aida::models {

template <typename T>
using VectorX = Eigen::Matrix<T, Eigen::Dynamic, 1>;

// log sum_i exp(x_i), shifted by the maximum.
template <typename T>
T LogSumExp(const VectorX<T>& x) {
  using std::exp;
  using std::log;
  const T m = x.maxCoeff();
  T sum = T(0);
  for (Eigen::Index i = 0; i < x.size(); ++i) sum += exp(x[i] - m);
  return m + log(sum);
}

// log softmax of a vector.
template <typename T>
VectorX<T> LogSoftmax(const VectorX<T>& x) {
  return (x.array() - LogSumExp(x)).matrix();
}

// Row-wise softmax: P(i, j) = exp(X(i, j)) / sum_j exp(X(i, j)).
template <typename T>
MatrixX<T> RowSoftmax(const MatrixX<T>& x) {
  MatrixX<T> p(x.rows(), x.cols());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    p.row(i) = LogSoftmax<T>(x.row(i).transpose()).array().exp().matrix().transpose();
  }
  return p;
}

// risk(s,a) = KL(T[a](.|s) || P~) = sum_s' T log T - sum_s' T log P~.
template <typename T>
MatrixX<T> EfeRisk(const std::vector<MatrixX<T>>& transition, const VectorX<T>& log_preference) {
  using std::log;
  const Eigen::Index S = log_preference.size(), A = static_cast<Eigen::Index>(transition.size());
  MatrixX<T> risk(S, A);
  for (Eigen::Index a = 0; a < A; ++a) {
    for (Eigen::Index s = 0; s < S; ++s) {
      T kl = T(0);
      for (Eigen::Index n = 0; n < S; ++n) kl += transition[a](s, n) * (log(transition[a](s, n)) - log_preference[n]);
      risk(s, a) = kl;
    }
  }
  return risk;
}

// ambiguity(s,a) = sum_s' T[a](s'|s) H(s'), H(s') the entropy (nats) of the observation density of s'.
template <typename T>
MatrixX<T> EfeAmbiguity(const std::vector<MatrixX<T>>& transition, const VectorX<T>& entropy) {
  const Eigen::Index S = entropy.size(), A = static_cast<Eigen::Index>(transition.size());
  MatrixX<T> ambiguity(S, A);
  for (Eigen::Index a = 0; a < A; ++a) ambiguity.col(a) = transition[a] * entropy;
  return ambiguity;
}

template <typename T>
MatrixX<T> EfeReward(const std::vector<MatrixX<T>>& transition, const VectorX<T>& log_preference, const VectorX<T>& entropy) {
  return -(EfeRisk(transition, log_preference) + EfeAmbiguity(transition, entropy));
}

}  // namespace aida::models
