// The active inference driving agent in the closed loop (one instance per vehicle). Each step:
//   x = flow(z-scored o);  l(s) = log O(o|s) = c_s . phi(x) + log|det|;  p = T[a_prev]^T b (p_0 after Reset);
//   b = normalise(exp(l - max l) * p);  pi(.|b) = softmax(Q_1^T b).
// The plan (transitions, quadratic coefficients, Q_1) is computed once per model and shared by every
// vehicle driven by it. Observe, ActionProbabilities and SampleAcceleration do not allocate.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "models/agent.h"
#include "models/aida_layout.h"
#include "models/aida_plan.h"

namespace aida::models {

class AidaAgent final : public DriverAgent {
 public:
  AidaAgent(AidaLayout layout, std::shared_ptr<const AidaPlan> plan, InputScaling scaling, Eigen::VectorXd action_means_mps2);
  void Reset() override;
  void Observe(const features::CarFollowingObservation& o) override;
  const Eigen::VectorXd& ActionProbabilities() const override { return probabilities_; }
  // Draws a_t ~ pi(.|b_t), remembers it as the action of the next prediction, returns its component mean.
  double SampleAcceleration(std::mt19937_64& rng) override;
  void SetTakenAction(int action) override { previous_action_ = action; }
  const Eigen::VectorXd& Belief() const override { return belief_; }
  int previous_action() const { return previous_action_; }
  // Stacks the agents' quadratic features and beliefs as columns: the likelihoods and Q_1^T b of the whole
  // fleet are one matrix product each.
  std::unique_ptr<FleetObserver> MakeFleetObserver() const override;

 private:
  friend class AidaFleet;
  // phi(x(o)) into `phi` (size F).
  template <typename Out>
  void Features(const features::CarFollowingObservation& o, Out&& phi);
  // p = T[a_prev]^T b (p_0 after Reset); b = normalise(exp(l - max l) * p).
  void UpdateBelief(const Eigen::Ref<const Eigen::VectorXd>& loglik);

  AidaLayout layout_;
  std::shared_ptr<const AidaPlan> plan_;
  std::optional<MlpEvaluator> flow_;
  InputScaling scaling_;
  Eigen::VectorXd action_means_;
  Eigen::VectorXd input_, x_, phi_, loglik_, belief_, prediction_, q_, probabilities_;
  int previous_action_ = -1;  // -1: the next Observe starts from the prior p_0
};

}  // namespace aida::models
