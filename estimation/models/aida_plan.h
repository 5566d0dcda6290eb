// Everything of the AIDA model that depends only on the parameters, computed once per parameter update
// (training) or once at load (closed loop): transition probabilities, the Gaussian observation model as
// quadratic-form coefficients, entropies, the EFE reward and the soft value iteration's Q_h; and the
// hand-derived adjoint that maps gradients with respect to these quantities back to theta.
//
// Quadratic form: with phi(x) = [x_i x_j (i <= j, row by row), x_1..x_D, 1] (F = D(D+1)/2 + D + 1 features),
//   log N(x; mu_s, Sigma_s) = c_s . phi(x),  c_s = [-P_ii/2 | -P_ij (i<j)], P mu, log n_s - mu^T P mu / 2,
// P = Sigma_s^{-1}, log n_s = -D/2 log(2 pi) - sum_i log L_ii, so the log-likelihoods of all states and all
// steps of a batch are one matrix product C Phi.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "models/aida_layout.h"

namespace aida::models {

struct AidaPlan {
  std::vector<Eigen::MatrixXd> transition;  // A x (S x S), T[a](s'|s) at (s, s')
  std::vector<Eigen::MatrixXd> transition_t;  // T[a] transposed: the prediction T[a]^T b as a column product
  Eigen::VectorXd log_preference;           // log P~(s)
  Eigen::VectorXd initial;                  // p_0(s)
  Eigen::MatrixXd means;                    // D x S, mu_s of the base Gaussians
  std::vector<Eigen::MatrixXd> cholesky;    // per state, D x D lower (tied: copies)
  std::vector<Eigen::MatrixXd> precision;   // per state, Sigma_s^{-1}
  Eigen::MatrixXd quadratic;                // S x F coefficients c_s (rows)
  Eigen::VectorXd entropy;                  // H(O(.|s)) of the base Gaussians (nats)
  Eigen::MatrixXd reward;                   // S x A, r = -EFE
  std::vector<Eigen::MatrixXd> q;           // q[h-1] = Q_h (S x A), h = 1..H
  Eigen::VectorXd masked_flow;              // flow parameters times the MADE mask (empty without flow)
  Eigen::VectorXd flow_mask;
  const Eigen::MatrixXd& q1() const { return q.front(); }
};

inline int NumQuadraticFeatures(int obs_dim) { return obs_dim * (obs_dim + 1) / 2 + obs_dim + 1; }

// phi(x) as defined above, written to `phi` (size F).
template <typename Vector, typename Out>
void QuadraticFeatures(const Vector& x, Out&& phi) {
  const Eigen::Index D = x.size();
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < D; ++i) {
    for (Eigen::Index j = i; j < D; ++j) phi[k++] = x[i] * x[j];
  }
  for (Eigen::Index i = 0; i < D; ++i) phi[k++] = x[i];
  phi[k] = 1.0;
}

void ComputePlan(const AidaLayout& layout, const double* theta, AidaPlan& plan);

// dJ/d(plan quantities) for a scalar objective J, as accumulated by the filter and the policy.
struct PlanAdjoint {
  Eigen::MatrixXd q1;                       // dJ/dQ_1 (S x A)
  std::vector<Eigen::MatrixXd> transition;  // dJ/dT[a] through the filter's predictions
  Eigen::VectorXd initial;                  // dJ/dp_0
  Eigen::MatrixXd quadratic;                // dJ/dC (S x F)
  void Reset(const AidaLayout& layout);
};

// Accumulates dJ/dtheta for all blocks but the flow (whose inputs are data: the objective backpropagates it).
// Runs the value iteration, reward, softmax and Cholesky adjoints; `adjoint.transition` is used as scratch.
void PlanBackward(const AidaLayout& layout, const double* theta, const AidaPlan& plan, PlanAdjoint& adjoint,
                  double* gradient);

}  // namespace aida::models
