#include "models/bc_rnn.h"

namespace aida::models {

BcRnnLayout::BcRnnLayout(int inputs, int hidden, std::vector<int> head_hidden, int num_actions)
    : gru(inputs, hidden), head([&] {
        std::vector<int> sizes = {hidden};
        sizes.insert(sizes.end(), head_hidden.begin(), head_hidden.end());
        sizes.push_back(num_actions);
        return sizes;
      }()) {}

namespace {

// The loss and gradient in arithmetic S: parameters, inputs and every pass in S; the loss accumulated in double.
template <typename S>
double LossAndGradient(const BcRnnLayout& L, const double* theta_double, const SequenceBatch& batch, double* gradient_double) {
  using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const int T = batch.num_steps();
  const Eigen::Index B = batch.inputs.empty() ? 0 : batch.inputs[0].rows();
  const int H = L.gru.hidden_size();
  const Vector theta_s = Eigen::Map<const Eigen::VectorXd>(theta_double, L.num_parameters()).cast<S>();
  const S* theta = theta_s.data();
  Vector gradient_s = Vector::Zero(L.num_parameters());
  S* gradient = gradient_s.data();
  // Forward: all hidden states, stacked time-major for one head pass; step t uses rows offset[t]..+n_t.
  std::vector<GruStepCache<S>> caches(T);
  std::vector<MatrixX<S>> inputs(T);
  std::vector<Vector> masks(T);
  std::vector<Eigen::Index> offset(T + 1, 0);
  for (int t = 0; t < T; ++t) {
    offset[t + 1] = offset[t] + batch.inputs[t].rows();
    inputs[t] = batch.inputs[t].cast<S>();
    masks[t] = batch.masks[t].cast<S>();
  }
  MatrixX<S> h = GruInitialState<S>(L.gru, theta, B), h_next;
  MatrixX<S> stacked(offset[T], H);
  std::vector<int> actions;
  std::vector<double> weights;
  actions.reserve(stacked.rows());
  weights.reserve(stacked.rows());
  for (int t = 0; t < T; ++t) {
    const Eigen::Index n = batch.inputs[t].rows();
    h.conservativeResize(n, Eigen::NoChange);  // the episodes that ended are the last rows
    GruStep<S>(L.gru, theta, inputs[t], masks[t], h, h_next, &caches[t]);
    stacked.middleRows(offset[t], n) = h_next;
    actions.insert(actions.end(), batch.actions[t].begin(), batch.actions[t].end());
    weights.insert(weights.end(), batch.masks[t].data(), batch.masks[t].data() + n);
    h = h_next;
  }
  MatrixX<S> logits;
  std::vector<MatrixX<S>> activations;
  MlpForward<S>(L.head, theta + L.head_offset(), stacked, logits, &activations);
  MatrixX<S> logits_gradient;
  const double loss = SoftmaxNllWithGradient(logits, actions, weights, batch.live_steps, logits_gradient);
  // Backward: the head once, then through time.
  MatrixX<S> d_stacked;
  MlpBackward<S>(L.head, theta + L.head_offset(), activations, logits_gradient, gradient + L.head_offset(), &d_stacked);
  MatrixX<S> dh = MatrixX<S>::Zero(T > 0 ? batch.inputs[T - 1].rows() : B, H);
  for (int t = T - 1; t >= 0; --t) {
    // Rows that ended at step t get no gradient from later steps.
    const Eigen::Index n = batch.inputs[t].rows(), later = dh.rows();
    dh.conservativeResize(n, Eigen::NoChange);
    dh.bottomRows(n - later).setZero();
    dh += d_stacked.middleRows(offset[t], n);
    dh = GruStepBackward<S>(L.gru, theta, inputs[t], masks[t], caches[t], dh, gradient);
  }
  dh.conservativeResize(B, Eigen::NoChange);
  if (T > 0) dh.bottomRows(B - batch.inputs[0].rows()).setZero();
  GruInitialStateBackward<S>(L.gru, dh, gradient);
  Eigen::Map<Eigen::VectorXd>(gradient_double, L.num_parameters()) = gradient_s.template cast<double>();
  return loss;
}

}  // namespace

double BcRnnLossAndGradient(const BcRnnLayout& L, const double* theta, const SequenceBatch& batch, double* gradient, Precision precision) {
  return precision == Precision::kFloat ? LossAndGradient<float>(L, theta, batch, gradient) : LossAndGradient<double>(L, theta, batch, gradient);
}

MatrixX<double> BcRnnActionProbabilities(const BcRnnLayout& L, const double* theta, const MatrixX<double>& inputs) {
  MatrixX<double> h = GruInitialState<double>(L.gru, theta, 1), h_next, logits;
  const Eigen::VectorXd mask = Eigen::VectorXd::Ones(1);
  MatrixX<double> probabilities(inputs.rows(), L.head.sizes().back());
  for (Eigen::Index t = 0; t < inputs.rows(); ++t) {
    GruStep<double>(L.gru, theta, inputs.row(t), mask, h, h_next);
    MlpForward<double>(L.head, theta + L.head_offset(), h_next, logits);
    const Eigen::RowVectorXd e = (logits.array() - logits.maxCoeff()).exp();
    probabilities.row(t) = e / e.sum();
    h = h_next;
  }
  return probabilities;
}

}  // namespace aida::models
