// Belief filter of the active inference agent in log space (paper appendix "AIDA Implementation"):
//   prediction  log p(s') = log sum_s T[a](s'|s) b(s)
//   update      log b(s') = log O(o|s') + log p(s') - log sigma(o|b,a),
//   sigma(o|b,a) = sum_s' O(o|s') p(s'), the predictive observation likelihood.
// Templated on the scalar; the training objective and the closed-loop agent use a scaled linear-space form
// of the same recursion (aida_objective.h) that is checked against this one.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "models/efe.h"

namespace aida::models {

// log p(s') = logsumexp_s ( log T[a](s'|s) + log b(s) ), `transition` row-stochastic (row = from).
template <typename T>
VectorX<T> PredictLogBelief(const MatrixX<T>& transition, const VectorX<T>& log_belief) {
  using std::log;
  const Eigen::Index S = log_belief.size();
  VectorX<T> log_prediction(S), terms(S);
  for (Eigen::Index to = 0; to < S; ++to) {
    for (Eigen::Index from = 0; from < S; ++from) terms[from] = log(transition(from, to)) + log_belief[from];
    log_prediction[to] = LogSumExp(terms);
  }
  return log_prediction;
}

// Bayes update of a log prediction by log O(o|s); writes the log posterior, returns log sigma(o|b,a).
template <typename T>
T UpdateLogBelief(const VectorX<T>& log_likelihood, const VectorX<T>& log_prediction, VectorX<T>& log_belief) {
  const VectorX<T> joint = log_likelihood + log_prediction;
  const T log_sigma = LogSumExp(joint);
  log_belief = (joint.array() - log_sigma).matrix();
  return log_sigma;
}

}  // namespace aida::models
