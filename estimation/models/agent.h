// The common driver-agent interface of evaluation and the closed loop, and the baseline agents. One agent
// instance per vehicle: Reset at the start of an episode, Observe each 100 ms step, then read the action
// distribution or sample an acceleration. After construction no call allocates.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <memory>
#include <random>
#include <typeinfo>
#include <vector>

#include "core/error.h"

#include "features/car_following_features.h"
#include "models/bc_rnn.h"
#include "models/idm.h"
#include "models/mlp.h"

namespace aida::models {

// z-scoring of the BC/AIDA inputs (gap, rel_speed, tau_inv).
struct InputScaling {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sd = Eigen::Vector3d::Ones();
  // ((gap, rel_speed, tau_inv) - mean) / sd
  Eigen::Vector3d Scale(const features::CarFollowingObservation& o) const {
    return (Eigen::Vector3d(o.gap_m, o.rel_speed_mps, o.tau_inv_per_s) - mean).cwiseQuotient(sd);
  }
};

class FleetObserver;

class DriverAgent {
 public:
  virtual ~DriverAgent() = default;
  virtual void Reset() = 0;
  virtual void Observe(const features::CarFollowingObservation& observation) = 0;
  // pi(a | history) after the latest Observe; empty for agents without discrete actions (IDM).
  virtual const Eigen::VectorXd& ActionProbabilities() const = 0;
  // Acceleration for the latest step: a discrete action drawn from pi mapped to its component mean (the
  // paper's protocol), or the deterministic rule for IDM.
  virtual double SampleAcceleration(std::mt19937_64& rng) = 0;
  // The discrete action actually taken at the latest step, for agents whose next belief depends on it
  // (AIDA); offline evaluation passes the recorded action after sampling. Others ignore it.
  virtual void SetTakenAction(int /*action*/) {}
  // Belief over hidden states after the latest Observe (AIDA); empty for the others.
  virtual const Eigen::VectorXd& Belief() const { return EmptyVector(); }
  // A fleet stepper for agents of this one's model (see FleetObserver); by default one Observe per agent.
  virtual std::unique_ptr<FleetObserver> MakeFleetObserver() const;

 protected:
  static const Eigen::VectorXd& EmptyVector() {
    static const Eigen::VectorXd empty;
    return empty;
  }
};

class IdmAgent final : public DriverAgent {
 public:
  explicit IdmAgent(const IdmParameters& parameters) : parameters_(parameters) {}
  void Reset() override {}
  void Observe(const features::CarFollowingObservation& o) override { observation_ = o; }
  const Eigen::VectorXd& ActionProbabilities() const override { return EmptyVector(); }
  // The rule's acceleration as realised over one 0.1 s step (a car at rest stays at rest; idm.h).
  double SampleAcceleration(std::mt19937_64&) override {
    const double a = IdmAcceleration(parameters_, observation_.speed_mps, observation_.gap_m, observation_.rel_speed_mps);
    return RealisedAcceleration(a, observation_.speed_mps, features::kStep_s);
  }

 private:
  IdmParameters parameters_;
  features::CarFollowingObservation observation_;
};

// Many agents of one model stepped together, as the SUMO controller steps its vehicles. An agent's Observe
// is a chain of matrix-vector products with parameters shared by all agents of the model; a fleet stacks
// the agents' inputs and states as columns, so each layer is one matrix-matrix product over the fleet (the
// BC models: several times cheaper per agent). Results equal each agent's own Observe to rounding.
class FleetObserver {
 public:
  virtual ~FleetObserver() = default;
  // agents[i]->Observe(observations[i]) for i < n. Every agent must be of the model the fleet was made from
  // (checked; AIDA_ASSERT aborts otherwise). Allocates only when n exceeds every earlier n.
  virtual void Observe(DriverAgent* const* agents, const features::CarFollowingObservation* observations, std::size_t n) = 0;
};

// For fleet implementations: resizes `m` to `rows` x (at least n) columns, doubling, so a slowly growing
// fleet reallocates rarely.
inline void EnsureColumns(Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index n) {
  if (m.rows() != rows || m.cols() < n) m.resize(rows, std::max(n, 2 * m.cols()));
}

// For fleet implementations: `agent` as an Agent of the fleet's model (its shared parameters, given by
// parameters_of, are the fleet's). Agents of other types or models must not enter a fleet: its parameters
// would be applied to them.
template <typename Agent, typename Parameters, typename ParametersOf>
Agent& FleetMember(DriverAgent* agent, const Parameters& parameters, ParametersOf parameters_of) {
  AIDA_ASSERT(typeid(*agent) == typeid(Agent), "an agent of another type in a fleet");
  Agent& a = static_cast<Agent&>(*agent);
  AIDA_ASSERT(parameters_of(a) == parameters, "an agent of another model in a fleet");
  return a;
}

// Draws an index from a probability vector with one uniform number (inverse CDF).
int SampleCategorical(const Eigen::VectorXd& probabilities, std::mt19937_64& rng);

// Shared by the BC agents: preallocated MLP evaluation on one input vector.
// Parameters shared by every agent of one model (read-only): one copy stays in cache for all vehicles.
using SharedParameters = std::shared_ptr<const Eigen::VectorXd>;

class MlpEvaluator {
 public:
  MlpEvaluator(MlpLayout layout, Eigen::VectorXd theta);
  // The MLP's parameters start at `offset` of the shared vector.
  MlpEvaluator(MlpLayout layout, SharedParameters parameters, Eigen::Index offset = 0);
  // The MLP's output for `input` (size = first layer); valid until the next call.
  const Eigen::VectorXd& Evaluate(const Eigen::VectorXd& input);
  // Softmax of the MLP's output for `input`, written to `probabilities`.
  void Probabilities(const Eigen::VectorXd& input, Eigen::VectorXd& probabilities);
  const MlpLayout& layout() const { return layout_; }
  const SharedParameters& parameters() const { return parameters_; }
  Eigen::Index offset() const { return theta_ - parameters_->data(); }

 private:
  MlpLayout layout_;
  SharedParameters parameters_;
  const double* theta_;  // parameters_->data() + offset
  std::vector<Eigen::VectorXd> buffers_;  // one per layer output
};

// The MLP on many inputs at once: column i of the input is one sample (rows = first layer).
class MlpColumns {
 public:
  MlpColumns(MlpLayout layout, SharedParameters parameters, Eigen::Index offset = 0);
  // Outputs for the first n columns of `input`, in the first n columns of the returned matrix; valid until
  // the next call.
  const Eigen::MatrixXd& Evaluate(const Eigen::MatrixXd& input, Eigen::Index n);
  const SharedParameters& parameters() const { return parameters_; }

 private:
  MlpLayout layout_;
  SharedParameters parameters_;
  const double* theta_;
  std::vector<Eigen::MatrixXd> buffers_;  // one per layer output, columns grown on demand
};

// probabilities = softmax(logits), max-shifted.
template <typename Logits>
void SoftmaxInto(const Logits& logits, Eigen::VectorXd& probabilities) {
  probabilities = (logits.array() - logits.maxCoeff()).exp();
  probabilities /= probabilities.sum();
}

class BcMlpAgent final : public DriverAgent {
 public:
  BcMlpAgent(MlpLayout layout, SharedParameters theta, InputScaling scaling, Eigen::VectorXd action_means_mps2);
  BcMlpAgent(MlpLayout layout, Eigen::VectorXd theta, InputScaling scaling, Eigen::VectorXd action_means_mps2)
      : BcMlpAgent(std::move(layout), std::make_shared<const Eigen::VectorXd>(std::move(theta)), scaling, std::move(action_means_mps2)) {}
  void Reset() override {}
  void Observe(const features::CarFollowingObservation& o) override;
  const Eigen::VectorXd& ActionProbabilities() const override { return probabilities_; }
  double SampleAcceleration(std::mt19937_64& rng) override { return action_means_[SampleCategorical(probabilities_, rng)]; }
  std::unique_ptr<FleetObserver> MakeFleetObserver() const override;

 private:
  friend class BcMlpFleet;
  MlpEvaluator mlp_;
  InputScaling scaling_;
  Eigen::VectorXd action_means_, input_, probabilities_;
};

class BcRnnAgent final : public DriverAgent {
 public:
  BcRnnAgent(BcRnnLayout layout, SharedParameters theta, InputScaling scaling, Eigen::VectorXd action_means_mps2);
  BcRnnAgent(BcRnnLayout layout, Eigen::VectorXd theta, InputScaling scaling, Eigen::VectorXd action_means_mps2)
      : BcRnnAgent(std::move(layout), std::make_shared<const Eigen::VectorXd>(std::move(theta)), scaling, std::move(action_means_mps2)) {}
  void Reset() override;
  void Observe(const features::CarFollowingObservation& o) override;
  const Eigen::VectorXd& ActionProbabilities() const override { return probabilities_; }
  double SampleAcceleration(std::mt19937_64& rng) override { return action_means_[SampleCategorical(probabilities_, rng)]; }
  std::unique_ptr<FleetObserver> MakeFleetObserver() const override;

 private:
  friend class BcRnnFleet;
  BcRnnLayout layout_;
  SharedParameters theta_;
  MlpEvaluator head_;
  InputScaling scaling_;
  Eigen::VectorXd action_means_, input_, h_, gates_i_, gates_h_, rz_, n_, probabilities_;
};

}  // namespace aida::models
