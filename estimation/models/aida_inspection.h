// Interpretability of a trained AIDA model (paper Sec. V-D): samples of each state's observation density
// with the action the policy takes on them, and the observation the agent prefers. Works in the z-scored
// observation space; callers map back to physical units.
#pragma once

#include <Eigen/Core>
#include <random>
#include <vector>

#include "models/aida_layout.h"
#include "models/aida_plan.h"

namespace aida::models {

// Inverse of the flow: o from x, solving x_i = (o_i - m_i(o_<i)) exp(-alpha_i(o_<i)) for i = 1..D in turn
// (D network passes). Without a flow, o = x.
Eigen::VectorXd InverseFlow(const AidaLayout& layout, const AidaPlan& plan, const Eigen::VectorXd& x);

// log O(o|s) for every state (flow included).
Eigen::VectorXd ObservationLogDensities(const AidaLayout& layout, const AidaPlan& plan, const Eigen::VectorXd& o);

struct ObservationSample {
  int state = 0;
  Eigen::VectorXd observation;      // z-scored o ~ O(.|state)
  int action = 0;                   // argmax_a pi(a|b) under the belief o induces (see SampleObservations)
  double log_preference = 0;        // log P~(o) = log sum_s P~(s) O(o|s)
};

// `per_state` samples of O(.|s) for every state. The action is the policy's most probable action under the
// belief the observation induces from a uniform prior, b(s) proportional to O(o|s).
std::vector<ObservationSample> SampleObservations(const AidaLayout& layout, const AidaPlan& plan, int per_state,
                                                  std::mt19937_64& rng);

// log P~(o) = log sum_s P~(s) O(o|s), the agent's preference over observations.
double LogPreferredDensity(const AidaLayout& layout, const AidaPlan& plan, const Eigen::VectorXd& o);

// argmax_o P~(o): gradient ascent with central-difference gradients and backtracking line search, started
// at every state's mean (mapped through the inverse flow); the best local maximum found.
Eigen::VectorXd PreferredObservation(const AidaLayout& layout, const AidaPlan& plan);

}  // namespace aida::models
