#include "models/aida_plan.h"

#include <Eigen/Dense>
#include <cmath>

#include "models/gaussian_observation.h"
#include "models/soft_value_iteration.h"

namespace aida::models {

void ComputePlan(const AidaLayout& layout, const double* theta, AidaPlan& plan) {
  const int S = layout.num_states, A = layout.num_actions, D = layout.obs_dim, H = layout.horizon;
  plan.transition.resize(A);
  for (int a = 0; a < A; ++a) {
    const Eigen::Map<const Eigen::MatrixXd> logits(theta + layout.transition_offset() + static_cast<Eigen::Index>(a) * S * S, S, S);
    Eigen::MatrixXd& t = plan.transition[a];
    t = (logits.colwise() - logits.rowwise().maxCoeff()).array().exp().matrix();
    t = t.array().colwise() / t.rowwise().sum().array();
  }
  plan.transition_t.resize(A);
  for (int a = 0; a < A; ++a) plan.transition_t[a] = plan.transition[a].transpose();
  plan.log_preference = LogSoftmax<double>(Eigen::Map<const Eigen::VectorXd>(theta + layout.preference_offset(), S));
  plan.initial = LogSoftmax<double>(Eigen::Map<const Eigen::VectorXd>(theta + layout.initial_offset(), S)).array().exp().matrix();

  plan.means = Eigen::Map<const Eigen::MatrixXd>(theta + layout.mean_offset(), D, S);
  const Eigen::MatrixXd& means = plan.means;
  plan.cholesky.resize(S);
  plan.precision.resize(S);
  plan.entropy.resize(S);
  plan.quadratic.resize(S, NumQuadraticFeatures(D));
  for (int s = 0; s < S; ++s) {
    const Eigen::MatrixXd& l = plan.cholesky[s] = CholeskyFactor(layout, theta, layout.cholesky_block_of_state(s));
    const Eigen::MatrixXd l_inv = l.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(D, D));
    const Eigen::MatrixXd& p = plan.precision[s] = l_inv.transpose() * l_inv;
    const Eigen::VectorXd mu = means.col(s);
    const Eigen::VectorXd p_mu = p * mu;
    Eigen::Index k = 0;
    for (int i = 0; i < D; ++i) {
      for (int j = i; j < D; ++j) plan.quadratic(s, k++) = i == j ? -0.5 * p(i, i) : -p(i, j);
    }
    for (int i = 0; i < D; ++i) plan.quadratic(s, k++) = p_mu[i];
    plan.quadratic(s, k) = -0.5 * kLog2Pi * D - l.diagonal().array().log().sum() - 0.5 * mu.dot(p_mu);
    plan.entropy[s] = GaussianEntropy<double>(l);
  }

  plan.reward = EfeReward<double>(plan.transition, plan.log_preference, plan.entropy);
  plan.q.resize(H);
  plan.q[H - 1] = plan.reward;
  for (int h = H - 1; h >= 1; --h) plan.q[h - 1] = SoftBellmanBackup<double>(plan.transition, plan.reward, plan.q[h]);

  if (layout.has_flow()) {
    plan.flow_mask = MadeMask(layout);
    plan.masked_flow = Eigen::Map<const Eigen::VectorXd>(theta + layout.flow_offset(), layout.num_flow()).cwiseProduct(plan.flow_mask);
  }
}

void PlanAdjoint::Reset(const AidaLayout& layout) {
  const int S = layout.num_states;
  q1.setZero(S, layout.num_actions);
  transition.resize(layout.num_actions);
  for (auto& t : transition) t.setZero(S, S);
  initial.setZero(S);
  quadratic.setZero(S, NumQuadraticFeatures(layout.obs_dim));
}

void PlanBackward(const AidaLayout& layout, const double* theta, const AidaPlan& plan, PlanAdjoint& adjoint,
                  double* gradient) {
  const int S = layout.num_states, A = layout.num_actions, D = layout.obs_dim, H = layout.horizon;
  std::vector<Eigen::MatrixXd>& t_bar = adjoint.transition;

  // Value iteration, h = 1..H-1:  Q_h = r + T V_{h+1},  V_{h+1} = logsumexp_a Q_{h+1};  Q_H = r.
  Eigen::MatrixXd r_bar = Eigen::MatrixXd::Zero(S, A), q_bar = adjoint.q1;
  for (int h = 1; h < H; ++h) {
    r_bar += q_bar;
    const Eigen::MatrixXd& q_next = plan.q[h];
    const Eigen::VectorXd v = SoftMaxOverActions<double>(q_next);
    Eigen::VectorXd v_bar = Eigen::VectorXd::Zero(S);
    for (int a = 0; a < A; ++a) {
      t_bar[a].noalias() += q_bar.col(a) * v.transpose();
      v_bar.noalias() += plan.transition[a].transpose() * q_bar.col(a);
    }
    // dV(s)/dQ(s,a) = pi(a|s) = exp(Q(s,a) - V(s)).
    q_bar = ((q_next.colwise() - v).array().exp().colwise() * v_bar.array()).matrix();
  }
  r_bar += q_bar;

  // Reward r(s,a) = -sum_s' T(s,s') [log T(s,s') - log P~(s') + H(s')].
  Eigen::VectorXd log_preference_bar = Eigen::VectorXd::Zero(S), entropy_bar = Eigen::VectorXd::Zero(S);
  for (int a = 0; a < A; ++a) {
    const Eigen::MatrixXd& t = plan.transition[a];
    const Eigen::VectorXd weighted_in = (r_bar.col(a).transpose() * t).transpose();  // sum_s r_bar(s,a) T(s,s')
    log_preference_bar += weighted_in;
    entropy_bar -= weighted_in;
    Eigen::MatrixXd dr_dt = t.array().log() + 1.0;
    dr_dt.rowwise() += (plan.entropy - plan.log_preference).transpose();
    t_bar[a] -= (dr_dt.array().colwise() * r_bar.col(a).array()).matrix();
    // Row softmax: dlogits(s,s') = T(s,s') [Tbar(s,s') - sum_s'' T(s,s'') Tbar(s,s'')].
    const Eigen::VectorXd row_dot = (t.array() * t_bar[a].array()).rowwise().sum();
    Eigen::Map<Eigen::MatrixXd> logits_grad(gradient + layout.transition_offset() + static_cast<Eigen::Index>(a) * S * S, S, S);
    logits_grad.array() += t.array() * (t_bar[a].array().colwise() - row_dot.array());
  }

  const Eigen::VectorXd preference = plan.log_preference.array().exp().matrix();
  Eigen::Map<Eigen::VectorXd>(gradient + layout.preference_offset(), S) += log_preference_bar - preference * log_preference_bar.sum();
  Eigen::Map<Eigen::VectorXd>(gradient + layout.initial_offset(), S) +=
      (plan.initial.array() * (adjoint.initial.array() - plan.initial.dot(adjoint.initial))).matrix();

  // Observation model, per state, from dJ/dc_s and dJ/dH(s) (see aida_plan.h for c_s):
  //   G = dJ/dP (symmetric), dJ/dSigma = -P G P, dJ/dL = 2 (dJ/dSigma) L, plus the log-determinant terms.
  const Eigen::Map<const Eigen::MatrixXd> means(theta + layout.mean_offset(), D, S);
  for (int s = 0; s < S; ++s) {
    const Eigen::RowVectorXd c_bar = adjoint.quadratic.row(s);
    const Eigen::MatrixXd& p = plan.precision[s];
    const Eigen::MatrixXd& l = plan.cholesky[s];
    const Eigen::VectorXd mu = means.col(s);
    Eigen::MatrixXd g(D, D);
    Eigen::Index k = 0;
    for (int i = 0; i < D; ++i) {
      for (int j = i; j < D; ++j, ++k) g(i, j) = g(j, i) = -0.5 * c_bar[k];
    }
    const Eigen::VectorXd lin_bar = c_bar.segment(k, D).transpose();
    const double const_bar = c_bar[k + D];
    g += 0.5 * (lin_bar * mu.transpose() + mu * lin_bar.transpose()) - 0.5 * const_bar * mu * mu.transpose();
    Eigen::MatrixXd l_bar = -2.0 * p * g * p * l;
    l_bar.diagonal().array() += (entropy_bar[s] - const_bar) / l.diagonal().array();
    Eigen::Map<Eigen::VectorXd>(gradient + layout.mean_offset() + static_cast<Eigen::Index>(s) * D, D) +=
        p * lin_bar - const_bar * (p * mu);
    double* block = gradient + layout.cholesky_offset() +
                    static_cast<Eigen::Index>(layout.cholesky_block_of_state(s)) * layout.cholesky_block_size();
    for (int i = 0; i < D; ++i) block[i] += l_bar(i, i) * l(i, i);  // L_ii = exp(eta_i)
    if (layout.covariance == CovarianceType::kDiagonal) continue;
    int m = D;
    for (int i = 1; i < D; ++i) {
      for (int j = 0; j < i; ++j) block[m++] += l_bar(i, j);
    }
  }
}

}  // namespace aida::models
