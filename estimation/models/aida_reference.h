// The whole AIDA model and its bi-level MAP objective written directly from the equations, templated on the
// scalar: the oracle (and, with ceres::Jet, the directional derivative) against which the fast batched
// objective with hand-derived adjoints (aida_objective.h) is checked. Not used in training or the closed loop.
//
// Objective (paper Eq. (formulation), with "log sum_t" read as "sum_t log", DESIGN.md sec. 4):
//   J = sum_episodes [ sum_{t=0}^{T-1} log pi(a_t|b_t) + lambda sum_{t=1}^{T-1} log sigma(o_t|b_{t-1},a_{t-1})
//                      + mu sum_{t=0}^{T-1-k} log sigma_k(o_{t+k}|b_t,a_t..a_{t+k-1}) ],
// with b_0 the posterior of the learned prior p_0 after o_0, and sigma_k the k-step observation prediction of
// the authors' code (b_t carried k steps through the recorded actions without observing; off when mu = 0).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "models/aida_layout.h"
#include "models/belief_filter.h"
#include "models/efe.h"
#include "models/gaussian_observation.h"
#include "models/soft_value_iteration.h"

namespace aida::models {

// One demonstration: z-scored observations (D x T, column t = o_t) and discrete actions a_t.
struct AidaSequence {
  Eigen::MatrixXd observations;
  std::vector<int> actions;
  int num_steps() const { return static_cast<int>(actions.size()); }
};

// The weights of the objective's terms beside the policy's.
struct AidaObjectiveWeights {
  double lambda = 1;           // one-step observation likelihood
  int prediction_steps = 0;    // k of the k-step prediction term
  double prediction_weight = 0;  // mu; the term is off when 0
  bool has_prediction() const { return prediction_steps > 0 && prediction_weight > 0; }
};

template <typename T>
struct AidaComponents {
  std::vector<MatrixX<T>> transition;  // A x (S x S), rows stochastic
  VectorX<T> log_preference, log_initial;
  MatrixX<T> means;                    // D x S
  std::vector<MatrixX<T>> cholesky;    // per state (tied: the same factor for all)
  std::vector<T> masked_flow;          // flow parameters times the MADE mask (empty without flow)
};

template <typename T>
AidaComponents<T> UnpackAida(const AidaLayout& layout, const T* theta) {
  const int S = layout.num_states, A = layout.num_actions, D = layout.obs_dim;
  AidaComponents<T> c;
  for (int a = 0; a < A; ++a) {
    const Eigen::Map<const MatrixX<T>> logits(theta + layout.transition_offset() + static_cast<Eigen::Index>(a) * S * S, S, S);
    c.transition.push_back(RowSoftmax<T>(logits));
  }
  c.log_preference = LogSoftmax<T>(Eigen::Map<const VectorX<T>>(theta + layout.preference_offset(), S));
  c.log_initial = LogSoftmax<T>(Eigen::Map<const VectorX<T>>(theta + layout.initial_offset(), S));
  c.means = Eigen::Map<const MatrixX<T>>(theta + layout.mean_offset(), D, S);
  for (int s = 0; s < S; ++s) c.cholesky.push_back(CholeskyFactor(layout, theta, layout.cholesky_block_of_state(s)));
  if (layout.has_flow()) {
    const Eigen::VectorXd mask = MadeMask(layout);
    for (Eigen::Index k = 0; k < mask.size(); ++k) c.masked_flow.push_back(theta[layout.flow_offset() + k] * T(mask[k]));
  }
  return c;
}

// Entropy of each state's base Gaussian (the paper's closed-form approximation when a flow is present).
template <typename T>
VectorX<T> StateEntropies(const AidaComponents<T>& c) {
  VectorX<T> h(static_cast<Eigen::Index>(c.cholesky.size()));
  for (Eigen::Index s = 0; s < h.size(); ++s) h[s] = GaussianEntropy(c.cholesky[s]);
  return h;
}

// log O(o|s) for every state.
template <typename T>
VectorX<T> ObservationLogLikelihoods(const AidaLayout& layout, const AidaComponents<T>& c, const Eigen::VectorXd& o) {
  VectorX<T> x = o.cast<T>();
  T log_det = T(0);
  if (layout.has_flow()) log_det = FlowForward<T>(layout, c.masked_flow.data(), o.cast<T>(), x);
  VectorX<T> ll(layout.num_states);
  for (int s = 0; s < layout.num_states; ++s) ll[s] = GaussianLogDensity<T>(c.cholesky[s], c.means.col(s), x) + log_det;
  return ll;
}

template <typename T>
MatrixX<T> PlanQ1(const AidaLayout& layout, const AidaComponents<T>& c) {
  return SoftValueIteration(c.transition, EfeReward(c.transition, c.log_preference, StateEntropies(c)), layout.horizon);
}

template <typename T>
T AidaReferenceObjective(const AidaLayout& layout, const T* theta, const std::vector<AidaSequence>& episodes,
                         const AidaObjectiveWeights& w) {
  const AidaComponents<T> c = UnpackAida(layout, theta);
  const MatrixX<T> q1 = PlanQ1(layout, c);
  const int k = w.has_prediction() ? w.prediction_steps : 0;
  T objective = T(0);
  for (const AidaSequence& e : episodes) {
    VectorX<T> log_belief = c.log_initial;
    for (int t = 0; t < e.num_steps(); ++t) {
      const VectorX<T> ll = ObservationLogLikelihoods(layout, c, e.observations.col(t));
      const VectorX<T> log_prediction = t == 0 ? c.log_initial : PredictLogBelief(c.transition[e.actions[t - 1]], log_belief);
      const T log_sigma = UpdateLogBelief(ll, log_prediction, log_belief);
      if (t > 0) objective += T(w.lambda) * log_sigma;
      objective += LogPolicy<T>(q1, log_belief.array().exp().matrix())[e.actions[t]];
      if (k > 0 && t + k < e.num_steps()) {
        VectorX<T> log_ahead = log_belief, unused;
        for (int m = 0; m < k; ++m) log_ahead = PredictLogBelief(c.transition[e.actions[t + m]], log_ahead);
        objective += T(w.prediction_weight) * UpdateLogBelief(ObservationLogLikelihoods(layout, c, e.observations.col(t + k)), log_ahead, unused);
      }
    }
  }
  return objective;
}

}  // namespace aida::models
