// Finite-horizon soft value iteration with the QMDP belief-action value (paper Eq. (soft_optimal_value),
// Theorem 1, Remark 3; DESIGN.md sec. 4). With temperature alpha = 1, a uniform default policy and no
// discount:
//   Q_H(s,a) = r(s,a);   V_h(s) = log sum_a exp Q_h(s,a);   Q_{h-1}(s,a) = r(s,a) + sum_s' T[a](s'|s) V_h(s'),
// and the soft-optimal policy of a belief b is pi(a|b) = softmax_a sum_s b(s) Q_1(s,a). Q_1 depends only on the
// parameters, so it is computed once per parameter update.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "models/efe.h"

namespace aida::models {

// V(s) = log sum_a exp Q(s,a), shifted by each row's maximum.
template <typename T>
VectorX<T> SoftMaxOverActions(const MatrixX<T>& q) {
  VectorX<T> v(q.rows());
  for (Eigen::Index s = 0; s < q.rows(); ++s) v[s] = LogSumExp<T>(q.row(s).transpose());
  return v;
}

// One soft Bellman backup: (B Q)(s,a) = r(s,a) + sum_s' T[a](s'|s) log sum_a' exp Q(s',a').
template <typename T>
MatrixX<T> SoftBellmanBackup(const std::vector<MatrixX<T>>& transition, const MatrixX<T>& reward, const MatrixX<T>& q) {
  const VectorX<T> v = SoftMaxOverActions(q);
  MatrixX<T> next(reward.rows(), reward.cols());
  for (Eigen::Index a = 0; a < reward.cols(); ++a) next.col(a) = reward.col(a) + transition[a] * v;
  return next;
}

// Q_1 of a horizon-H problem (H >= 1): H - 1 backups starting from Q_H = r.
template <typename T>
MatrixX<T> SoftValueIteration(const std::vector<MatrixX<T>>& transition, const MatrixX<T>& reward, int horizon) {
  MatrixX<T> q = reward;
  for (int h = 1; h < horizon; ++h) q = SoftBellmanBackup(transition, reward, q);
  return q;
}

// QMDP belief-action value Q(b,a) = sum_s b(s) Q_1(s,a) and its log policy log softmax_a Q(b,a).
template <typename T>
VectorX<T> LogPolicy(const MatrixX<T>& q1, const VectorX<T>& belief) {
  return LogSoftmax<T>(q1.transpose() * belief);
}

}  // namespace aida::models
