#include "models/agent.h"
#include "core/random.h"

#include <cmath>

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
  const Eigen::VectorXd& logits = Evaluate(input);
  probabilities = (logits.array() - logits.maxCoeff()).exp();
  probabilities /= probabilities.sum();
}

BcMlpAgent::BcMlpAgent(MlpLayout layout, SharedParameters theta, InputScaling scaling, Eigen::VectorXd action_means_mps2)
    : mlp_(std::move(layout), std::move(theta)),
      scaling_(scaling),
      action_means_(std::move(action_means_mps2)),
      input_(3),
      probabilities_(Eigen::VectorXd::Constant(action_means_.size(), 1.0 / action_means_.size())) {}

void BcMlpAgent::Observe(const features::CarFollowingObservation& o) {
  input_ << o.gap_m, o.rel_speed_mps, o.tau_inv_per_s;
  input_ = (input_ - scaling_.mean).cwiseQuotient(scaling_.sd);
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
      probabilities_(Eigen::VectorXd::Constant(action_means_.size(), 1.0 / action_means_.size())) {
  Reset();
}

void BcRnnAgent::Reset() { h_ = theta_->segment(layout_.gru.h0(), layout_.gru.hidden_size()); }

void BcRnnAgent::Observe(const features::CarFollowingObservation& o) {
  // The GRU equations of gru.h for one sample, in place.
  const GruLayout& L = layout_.gru;
  const int H = L.hidden_size();
  input_ << o.gap_m, o.rel_speed_mps, o.tau_inv_per_s;
  input_ = (input_ - scaling_.mean).cwiseQuotient(scaling_.sd);
  const Eigen::VectorXd& theta = *theta_;
  const Eigen::Map<const Eigen::MatrixXd> w_i(theta.data() + L.w_i(), L.input_size(), 3 * H), w_h(theta.data() + L.w_h(), H, 3 * H);
  gates_i_.noalias() = w_i.transpose() * input_;
  gates_i_ += theta.segment(L.b_i(), 3 * H);
  gates_h_.noalias() = w_h.transpose() * h_;
  gates_h_ += theta.segment(L.b_h(), 3 * H);
  for (int k = 0; k < H; ++k) {
    const double r = 1.0 / (1.0 + std::exp(-(gates_i_[k] + gates_h_[k])));
    const double z = 1.0 / (1.0 + std::exp(-(gates_i_[H + k] + gates_h_[H + k])));
    const double n = std::tanh(gates_i_[2 * H + k] + r * gates_h_[2 * H + k]);
    h_[k] = (1.0 - z) * n + z * h_[k];
  }
  head_.Probabilities(h_, probabilities_);
}

}  // namespace aida::models
