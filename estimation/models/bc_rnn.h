// BC-RNN (DESIGN.md sec. 4): GRU(3 -> 30, learned h0) over the z-scored observations (d, dv, tau_inv) of a
// whole episode, then an MLP head 30 -> 30 -> 30 -> 30 -> K on every hidden state; pi(a_t | o_0..t).
// Parameters: [GRU | head] in one flat vector. The loss over a padded batch is the mean NLL per live step;
// the head runs once on all live hidden states stacked, so the inner loops are matrix products.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "models/gru.h"
#include "models/mlp.h"
#include "models/softmax_loss.h"

namespace aida::models {

struct BcRnnLayout {
  GruLayout gru;
  MlpLayout head;
  BcRnnLayout(int inputs, int hidden, std::vector<int> head_hidden, int num_actions);
  Eigen::Index head_offset() const { return gru.num_parameters(); }
  Eigen::Index num_parameters() const { return gru.num_parameters() + head.num_parameters(); }
};

// Time-major batch: step t holds inputs (n_t x I), mask (1 where row b has step t) and actions. Rows are
// episodes; n_t may shrink over time (n_t <= n_{t-1}): then the episodes still running must be the first
// n_t rows (sorted by length, longest first), so finished ones cost nothing. A padded batch (constant n_t,
// masks 0 after an episode's end) is the other valid form; both give the same loss.
struct SequenceBatch {
  std::vector<MatrixX<double>> inputs;
  std::vector<Eigen::VectorXd> masks;
  std::vector<std::vector<int>> actions;
  double live_steps = 0;
  int num_steps() const { return static_cast<int>(inputs.size()); }
};

// Mean NLL per live step, templated for the Jet check.
template <typename T>
T BcRnnLoss(const BcRnnLayout& L, const T* theta, const SequenceBatch& batch) {
  const Eigen::Index B = batch.inputs.empty() ? 0 : batch.inputs[0].rows();
  MatrixX<T> h = GruInitialState<T>(L.gru, theta, B), h_next;
  T total = T(0);
  for (int t = 0; t < batch.num_steps(); ++t) {
    h.conservativeResize(batch.inputs[t].rows(), Eigen::NoChange);  // drop the episodes that ended
    GruStep<T>(L.gru, theta, batch.inputs[t].cast<T>(), batch.masks[t].cast<T>(), h, h_next);
    MatrixX<T> logits;
    MlpForward<T>(L.head, theta + L.head_offset(), h_next, logits);
    const std::vector<double> w(batch.masks[t].data(), batch.masks[t].data() + batch.masks[t].size());
    total += SoftmaxNll<T>(logits, batch.actions[t], w, batch.live_steps);
    h = h_next;
  }
  return total;
}

// Loss and exact gradient by backpropagation through time, in `precision` (mlp.h). `gradient` is overwritten.
double BcRnnLossAndGradient(const BcRnnLayout& L, const double* theta, const SequenceBatch& batch, double* gradient,
                            Precision precision = Precision::kDouble);

// Per-step action probabilities of one episode (rows = steps), for evaluation.
MatrixX<double> BcRnnActionProbabilities(const BcRnnLayout& L, const double* theta, const MatrixX<double>& inputs);

}  // namespace aida::models
