#include "models/aida_agent.h"

#include <cmath>

namespace aida::models {

AidaAgent::AidaAgent(AidaLayout layout, std::shared_ptr<const AidaPlan> plan, InputScaling scaling,
                     Eigen::VectorXd action_means_mps2)
    : layout_(layout),
      plan_(std::move(plan)),
      scaling_(scaling),
      action_means_(std::move(action_means_mps2)),
      input_(layout.obs_dim),
      x_(layout.obs_dim),
      phi_(NumQuadraticFeatures(layout.obs_dim)),
      loglik_(layout.num_states),
      belief_(plan_->initial),
      prediction_(layout.num_states),
      q_(layout.num_actions),
      probabilities_(Eigen::VectorXd::Constant(layout.num_actions, 1.0 / layout.num_actions)) {
  // The flow weights stay in the shared plan (aliasing pointer): no copy per agent.
  if (layout_.has_flow()) flow_.emplace(layout_.flow_layout(), SharedParameters(plan_, &plan_->masked_flow));
}

void AidaAgent::Reset() {
  previous_action_ = -1;
  belief_ = plan_->initial;
  probabilities_.setConstant(1.0 / layout_.num_actions);
}

void AidaAgent::Observe(const features::CarFollowingObservation& o) {
  const int D = layout_.obs_dim;
  input_ << o.gap_m, o.rel_speed_mps, o.tau_inv_per_s;
  input_ = (input_ - scaling_.mean).cwiseQuotient(scaling_.sd);
  if (flow_) {
    // x_i = (o_i - m_i) exp(-alpha_i) (gaussian_observation.h). The flow's log-determinant is common to all
    // states and cancels in the normalised belief.
    const Eigen::VectorXd& out = flow_->Evaluate(input_);
    x_ = (input_ - out.head(D)).cwiseProduct((-out.tail(D)).array().exp().matrix());
  } else {
    x_ = input_;
  }
  QuadraticFeatures(x_, phi_);
  loglik_.noalias() = plan_->quadratic * phi_;
  if (previous_action_ < 0) {
    prediction_ = plan_->initial;
  } else {
    prediction_.noalias() = plan_->transition[previous_action_].transpose() * belief_;
  }
  const double m = loglik_.maxCoeff();
  belief_ = ((loglik_.array() - m).exp() * prediction_.array()).matrix();
  belief_ /= belief_.sum();
  q_.noalias() = plan_->q1().transpose() * belief_;
  probabilities_ = (q_.array() - q_.maxCoeff()).exp();
  probabilities_ /= probabilities_.sum();
}

double AidaAgent::SampleAcceleration(std::mt19937_64& rng) {
  previous_action_ = SampleCategorical(probabilities_, rng);
  return action_means_[previous_action_];
}

}  // namespace aida::models
