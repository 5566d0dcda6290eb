#include "models/agent.h"

#include <cmath>

#include "core/error.h"
#include "core/random.h"

namespace aida::models {

int SampleCategorical(const Eigen::VectorXd& probabilities, std::mt19937_64& rng) {
  double u = Uniform01(rng);
  const Eigen::Index n = probabilities.size();
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    if (u < probabilities[k]) return static_cast<int>(k);
    u -= probabilities[k];
  }
  return static_cast<int>(n - 1);
}

MlpEvaluator::MlpEvaluator(MlpLayout layout, Eigen::VectorXd theta)
    : MlpEvaluator(std::move(layout), std::make_shared<const Eigen::VectorXd>(std::move(theta))) {}

MlpEvaluator::MlpEvaluator(MlpLayout layout, SharedParameters parameters, Eigen::Index offset)
    : layout_(std::move(layout)), parameters_(std::move(parameters)), theta_(parameters_->data() + offset) {
  for (int l = 0; l < layout_.num_layers(); ++l) buffers_.emplace_back(layout_.sizes()[l + 1]);
}

const Eigen::VectorXd& MlpEvaluator::Evaluate(const Eigen::VectorXd& input) {
  // y_{l+1} = relu(W_l^T y_l + b_l): the single-sample form of MlpForward's batch rows.
  const Eigen::VectorXd* current = &input;
  for (int l = 0; l < layout_.num_layers(); ++l) {
    const int n_in = layout_.sizes()[l], n_out = layout_.sizes()[l + 1];
    const Eigen::Map<const Eigen::MatrixXd> w(theta_ + layout_.weight_offset(l), n_in, n_out);
    const Eigen::Map<const Eigen::VectorXd> b(theta_ + layout_.bias_offset(l), n_out);
    Eigen::VectorXd& out = buffers_[l];
    out.noalias() = w.transpose() * *current;
    out += b;
    if (l + 1 < layout_.num_layers()) out = out.cwiseMax(0.0);
    current = &out;
  }
  return *current;
}

void MlpEvaluator::Probabilities(const Eigen::VectorXd& input, Eigen::VectorXd& probabilities) {
  SoftmaxInto(Evaluate(input), probabilities);
}

namespace {

// The GRU cell update of gru.h from the gate pre-activations a = x W_i + b_i and c = h W_h + b_h (3H rows
// in blocks r, z, n; one column per sample): r, z = sigmoid(a + c), n = tanh(a_n + r c_n) computed as
// 2 sigmoid(2 v) - 1 like GruStep (Eigen vectorises exp for doubles, not tanh), h <- (1 - z) n + z h.
template <typename A, typename C, typename RZ, typename N, typename Hidden>
void GruUpdate(const A& a, const C& c, RZ& rz, N& n, Hidden& h) {
  const Eigen::Index H = h.rows();
  rz = (1.0 + (-(a.topRows(2 * H) + c.topRows(2 * H))).array().exp()).inverse().matrix();
  n = (2.0 * (1.0 + (-2.0 * (a.bottomRows(H).array() + rz.topRows(H).array() * c.bottomRows(H).array())).exp()).inverse() - 1.0).matrix();
  h = ((1.0 - rz.bottomRows(H).array()) * n.array() + rz.bottomRows(H).array() * h.array()).matrix();
}

// One Observe per agent: models whose step has no batched form.
class LoopFleet final : public FleetObserver {
 public:
  void Observe(DriverAgent* const* agents, const features::CarFollowingObservation* observations, std::size_t n) override {
    for (std::size_t i = 0; i < n; ++i) agents[i]->Observe(observations[i]);
  }
};

}  // namespace

std::unique_ptr<FleetObserver> DriverAgent::MakeFleetObserver() const { return std::make_unique<LoopFleet>(); }

MlpColumns::MlpColumns(MlpLayout layout, SharedParameters parameters, Eigen::Index offset)
    : layout_(std::move(layout)), parameters_(std::move(parameters)), theta_(parameters_->data() + offset), buffers_(layout_.num_layers()) {}

const Eigen::MatrixXd& MlpColumns::Evaluate(const Eigen::MatrixXd& input, Eigen::Index n) {
  // Y_{l+1} = relu(W_l^T Y_l + b_l 1^T), column by column the same as MlpEvaluator. Kept apart from
  // MlpEvaluator's loop: one loop over column blocks would route the single sample through Eigen's
  // dynamic-width product (measured 10-20 % slower per BC step than the vector product).
  const Eigen::MatrixXd* current = &input;
  for (int l = 0; l < layout_.num_layers(); ++l) {
    const int n_in = layout_.sizes()[l], n_out = layout_.sizes()[l + 1];
    const Eigen::Map<const Eigen::MatrixXd> w(theta_ + layout_.weight_offset(l), n_in, n_out);
    const Eigen::Map<const Eigen::VectorXd> b(theta_ + layout_.bias_offset(l), n_out);
    EnsureColumns(buffers_[l], n_out, n);
    auto out = buffers_[l].leftCols(n);
    out.noalias() = w.transpose() * current->leftCols(n);
    out.colwise() += b;
    if (l + 1 < layout_.num_layers()) out = out.cwiseMax(0.0);
    current = &buffers_[l];
  }
  return *current;
}

class BcMlpFleet final : public FleetObserver {
 public:
  explicit BcMlpFleet(const BcMlpAgent& model) : mlp_(model.mlp_.layout(), model.mlp_.parameters(), model.mlp_.offset()) {}

  void Observe(DriverAgent* const* agents, const features::CarFollowingObservation* observations, std::size_t count) override {
    const auto n = static_cast<Eigen::Index>(count);
    EnsureColumns(x_, 3, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto parameters_of = [](const BcMlpAgent& a) -> const SharedParameters& { return a.mlp_.parameters(); };
      x_.col(i) = FleetMember<BcMlpAgent>(agents[i], mlp_.parameters(), parameters_of).scaling_.Scale(observations[i]);
    }
    const Eigen::MatrixXd& logits = mlp_.Evaluate(x_, n);
    for (Eigen::Index i = 0; i < n; ++i) SoftmaxInto(logits.col(i), static_cast<BcMlpAgent*>(agents[i])->probabilities_);
  }

 private:
  MlpColumns mlp_;
  Eigen::MatrixXd x_;
};

BcMlpAgent::BcMlpAgent(MlpLayout layout, SharedParameters theta, InputScaling scaling, Eigen::VectorXd action_means_mps2)
    : mlp_(std::move(layout), std::move(theta)),
      scaling_(scaling),
      action_means_(std::move(action_means_mps2)),
      input_(3),
      probabilities_(Eigen::VectorXd::Constant(action_means_.size(), 1.0 / action_means_.size())) {}

void BcMlpAgent::Observe(const features::CarFollowingObservation& o) {
  input_ = scaling_.Scale(o);
  mlp_.Probabilities(input_, probabilities_);
}

BcRnnAgent::BcRnnAgent(BcRnnLayout layout, SharedParameters theta, InputScaling scaling, Eigen::VectorXd action_means_mps2)
    : layout_(std::move(layout)),
      theta_(std::move(theta)),
      head_(layout_.head, theta_, layout_.head_offset()),
      scaling_(scaling),
      action_means_(std::move(action_means_mps2)),
      input_(3),
      h_(layout_.gru.hidden_size()),
      gates_i_(3 * layout_.gru.hidden_size()),
      gates_h_(3 * layout_.gru.hidden_size()),
      rz_(2 * layout_.gru.hidden_size()),
      n_(layout_.gru.hidden_size()),
      probabilities_(Eigen::VectorXd::Constant(action_means_.size(), 1.0 / action_means_.size())) {
  Reset();
}

void BcRnnAgent::Reset() { h_ = theta_->segment(layout_.gru.h0(), layout_.gru.hidden_size()); }

void BcRnnAgent::Observe(const features::CarFollowingObservation& o) {
  // The GRU equations of gru.h for one sample, in place.
  const GruLayout& L = layout_.gru;
  const int H = L.hidden_size();
  input_ = scaling_.Scale(o);
  const Eigen::VectorXd& theta = *theta_;
  const Eigen::Map<const Eigen::MatrixXd> w_i(theta.data() + L.w_i(), L.input_size(), 3 * H), w_h(theta.data() + L.w_h(), H, 3 * H);
  gates_i_.noalias() = w_i.transpose() * input_;
  gates_i_ += theta.segment(L.b_i(), 3 * H);
  gates_h_.noalias() = w_h.transpose() * h_;
  gates_h_ += theta.segment(L.b_h(), 3 * H);
  GruUpdate(gates_i_, gates_h_, rz_, n_, h_);
  head_.Probabilities(h_, probabilities_);
}

std::unique_ptr<FleetObserver> BcMlpAgent::MakeFleetObserver() const { return std::make_unique<BcMlpFleet>(*this); }

// The GRU of every agent at once: inputs and hidden states as columns (H x n), gates as (3H x n).
class BcRnnFleet final : public FleetObserver {
 public:
  explicit BcRnnFleet(const BcRnnAgent& model) : layout_(model.layout_), theta_(model.theta_), head_(layout_.head, theta_, layout_.head_offset()) {}

  void Observe(DriverAgent* const* agents, const features::CarFollowingObservation* observations, std::size_t count) override {
    const GruLayout& L = layout_.gru;
    const int H = L.hidden_size();
    const auto n = static_cast<Eigen::Index>(count);
    EnsureColumns(x_, L.input_size(), n);
    EnsureColumns(h_, H, n);
    EnsureColumns(a_, 3 * H, n);
    EnsureColumns(c_, 3 * H, n);
    EnsureColumns(rz_, 2 * H, n);
    EnsureColumns(n_, H, n);
    const auto parameters_of = [](const BcRnnAgent& a) -> const SharedParameters& { return a.theta_; };
    for (Eigen::Index i = 0; i < n; ++i) {
      const BcRnnAgent& a = FleetMember<BcRnnAgent>(agents[i], theta_, parameters_of);
      x_.col(i) = a.scaling_.Scale(observations[i]);
      h_.col(i) = a.h_;
    }
    const double* theta = theta_->data();
    const Eigen::Map<const Eigen::MatrixXd> w_i(theta + L.w_i(), L.input_size(), 3 * H), w_h(theta + L.w_h(), H, 3 * H);
    const Eigen::Map<const Eigen::VectorXd> b_i(theta + L.b_i(), 3 * H), b_h(theta + L.b_h(), 3 * H);
    auto a = a_.leftCols(n), c = c_.leftCols(n);
    a.noalias() = w_i.transpose() * x_.leftCols(n);
    a.colwise() += b_i;
    c.noalias() = w_h.transpose() * h_.leftCols(n);
    c.colwise() += b_h;
    auto h = h_.leftCols(n), rz = rz_.leftCols(n), gate_n = n_.leftCols(n);
    GruUpdate(a, c, rz, gate_n, h);
    const Eigen::MatrixXd& logits = head_.Evaluate(h_, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      auto& agent = static_cast<BcRnnAgent&>(*agents[i]);
      agent.h_ = h.col(i);
      SoftmaxInto(logits.col(i), agent.probabilities_);
    }
  }

 private:
  BcRnnLayout layout_;
  SharedParameters theta_;
  MlpColumns head_;
  Eigen::MatrixXd x_, h_, a_, c_, rz_, n_;
};

std::unique_ptr<FleetObserver> BcRnnAgent::MakeFleetObserver() const { return std::make_unique<BcRnnFleet>(*this); }

}  // namespace aida::models
