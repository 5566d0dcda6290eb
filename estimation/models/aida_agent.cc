#include "models/aida_agent.h"

#include <cmath>

#include "models/small_product.h"

namespace aida::models {

namespace {

// The flow's base coordinates x = (o - m) exp(-alpha) from the inputs o (D rows, one sample per column) and
// the network's output [m; alpha] (2D rows) for them, into `x`.
template <typename Input, typename Output, typename X>
void FlowBase(const Input& o, const Output& out, X&& x) {
  const Eigen::Index D = o.rows();
  x = ((o - out.topRows(D)).array() * (-out.bottomRows(D)).array().exp()).matrix();
}

}  // namespace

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

template <typename Out>
void AidaAgent::Features(const features::CarFollowingObservation& o, Out&& phi) {
  input_ = scaling_.Scale(o);
  if (flow_) {
    // x_i = (o_i - m_i) exp(-alpha_i) (gaussian_observation.h). The flow's log-determinant is common to all
    // states and cancels in the normalised belief.
    FlowBase(input_, flow_->Evaluate(input_), x_);
  } else {
    x_ = input_;
  }
  QuadraticFeatures(x_, phi);
}

void AidaAgent::UpdateBelief(const Eigen::Ref<const Eigen::VectorXd>& loglik) {
  if (previous_action_ < 0) {
    prediction_ = plan_->initial;
  } else {
    SquareProduct<false>(plan_->transition_t[previous_action_], belief_.data(), prediction_.data());
  }
  const double m = loglik.maxCoeff();
  belief_ = ((loglik.array() - m).exp() * prediction_.array()).matrix();
  belief_ /= belief_.sum();
}

void AidaAgent::Observe(const features::CarFollowingObservation& o) {
  Features(o, phi_);
  loglik_.noalias() = plan_->quadratic * phi_;
  UpdateBelief(loglik_);
  q_.noalias() = plan_->q1().transpose() * belief_;
  SoftmaxInto(q_, probabilities_);
}

// Columns are agents: the scaled observations (D x n) through the flow as one network pass over the fleet,
// Phi (F x n) -> L = C Phi (S x n); each agent's belief update; B (S x n) -> Q_1^T B.
class AidaFleet final : public FleetObserver {
 public:
  explicit AidaFleet(const AidaAgent& model) : plan_(model.plan_), layout_(model.layout_), scaling_(model.scaling_) {
    if (layout_.has_flow()) flow_.emplace(layout_.flow_layout(), SharedParameters(plan_, &plan_->masked_flow));
  }

  void Observe(DriverAgent* const* agents, const features::CarFollowingObservation* observations, std::size_t count) override {
    const auto n = static_cast<Eigen::Index>(count);
    const Eigen::Index D = layout_.obs_dim;
    EnsureColumns(input_, D, n);
    EnsureColumns(x_, D, n);
    EnsureColumns(phi_, NumQuadraticFeatures(layout_.obs_dim), n);
    EnsureColumns(loglik_, layout_.num_states, n);
    EnsureColumns(belief_, layout_.num_states, n);
    EnsureColumns(q_, layout_.num_actions, n);
    const auto plan_of = [](const AidaAgent& a) -> const std::shared_ptr<const AidaPlan>& { return a.plan_; };
    for (Eigen::Index i = 0; i < n; ++i) {
      FleetMember<AidaAgent>(agents[i], plan_, plan_of);
      input_.col(i) = scaling_.Scale(observations[i]);
    }
    if (flow_) {
      FlowBase(input_.leftCols(n), flow_->Evaluate(input_, n).leftCols(n), x_.leftCols(n));
    } else {
      x_.leftCols(n) = input_.leftCols(n);
    }
    for (Eigen::Index i = 0; i < n; ++i) QuadraticFeatures(x_.col(i), phi_.col(i));
    loglik_.leftCols(n).noalias() = plan_->quadratic * phi_.leftCols(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      auto& a = static_cast<AidaAgent&>(*agents[i]);
      a.UpdateBelief(loglik_.col(i));
      belief_.col(i) = a.belief_;
    }
    q_.leftCols(n).noalias() = plan_->q1().transpose() * belief_.leftCols(n);
    for (Eigen::Index i = 0; i < n; ++i) SoftmaxInto(q_.col(i), static_cast<AidaAgent&>(*agents[i]).probabilities_);
  }

 private:
  std::shared_ptr<const AidaPlan> plan_;
  AidaLayout layout_;
  InputScaling scaling_;  // the model's, as every member's
  std::optional<MlpColumns> flow_;
  Eigen::MatrixXd input_, x_, phi_, loglik_, belief_, q_;
};

std::unique_ptr<FleetObserver> AidaAgent::MakeFleetObserver() const { return std::make_unique<AidaFleet>(*this); }

double AidaAgent::SampleAcceleration(std::mt19937_64& rng) {
  previous_action_ = SampleCategorical(probabilities_, rng);
  return action_means_[previous_action_];
}

}  // namespace aida::models
