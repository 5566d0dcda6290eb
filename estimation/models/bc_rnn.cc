#include "models/bc_rnn.h"

namespace aida::models {

BcRnnLayout::BcRnnLayout(int inputs, int hidden, std::vector<int> head_hidden, int num_actions)
    : gru(inputs, hidden), head([&] {
        std::vector<int> sizes = {hidden};
        sizes.insert(sizes.end(), head_hidden.begin(), head_hidden.end());
        sizes.push_back(num_actions);
        return sizes;
      }()) {}

double BcRnnLossAndGradient(const BcRnnLayout& L, const double* theta, const SequenceBatch& batch, double* gradient) {
  const int T = batch.num_steps();
  const Eigen::Index B = batch.inputs.empty() ? 0 : batch.inputs[0].rows();
  const int H = L.gru.hidden_size();
  Eigen::Map<Eigen::VectorXd>(gradient, L.num_parameters()).setZero();
  // Forward: all hidden states, stacked time-major for one head pass; step t uses rows offset[t]..+n_t.
  std::vector<GruStepCache> caches(T);
  std::vector<Eigen::Index> offset(T + 1, 0);
  for (int t = 0; t < T; ++t) offset[t + 1] = offset[t] + batch.inputs[t].rows();
  MatrixX<double> h = GruInitialState<double>(L.gru, theta, B), h_next;
  MatrixX<double> stacked(offset[T], H);
  std::vector<int> actions;
  std::vector<double> weights;
  actions.reserve(stacked.rows());
  weights.reserve(stacked.rows());
  for (int t = 0; t < T; ++t) {
    const Eigen::Index n = batch.inputs[t].rows();
    h.conservativeResize(n, Eigen::NoChange);  // the episodes that ended are the last rows
    GruStep<double>(L.gru, theta, batch.inputs[t], batch.masks[t], h, h_next, &caches[t]);
    stacked.middleRows(offset[t], n) = h_next;
    actions.insert(actions.end(), batch.actions[t].begin(), batch.actions[t].end());
    weights.insert(weights.end(), batch.masks[t].data(), batch.masks[t].data() + n);
    h = h_next;
  }
  MatrixX<double> logits;
  std::vector<MatrixX<double>> activations;
  MlpForward<double>(L.head, theta + L.head_offset(), stacked, logits, &activations);
  MatrixX<double> logits_gradient;
  const double loss = SoftmaxNllWithGradient(logits, actions, weights, batch.live_steps, logits_gradient);
  // Backward: the head once, then through time.
  MatrixX<double> d_stacked;
  MlpBackward(L.head, theta + L.head_offset(), activations, logits_gradient, gradient + L.head_offset(), &d_stacked);
  MatrixX<double> dh = MatrixX<double>::Zero(T > 0 ? batch.inputs[T - 1].rows() : B, H);
  for (int t = T - 1; t >= 0; --t) {
    // Rows that ended at step t get no gradient from later steps.
    const Eigen::Index n = batch.inputs[t].rows(), later = dh.rows();
    dh.conservativeResize(n, Eigen::NoChange);
    dh.bottomRows(n - later).setZero();
    dh += d_stacked.middleRows(offset[t], n);
    dh = GruStepBackward(L.gru, theta, batch.inputs[t], batch.masks[t], caches[t], dh, gradient);
  }
  dh.conservativeResize(B, Eigen::NoChange);
  if (T > 0) dh.bottomRows(B - batch.inputs[0].rows()).setZero();
  GruInitialStateBackward(L.gru, dh, gradient);
  return loss;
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
