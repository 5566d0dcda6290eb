// Multi-layer perceptron with ReLU hidden layers, parameters in one flat vector (so optimisers, gradient
// checks and model files see a single array). Forward is templated on the scalar (double, ceres::Jet);
// the hand-written backward pass (double and float) is checked against both.
//
// Layout per layer l (sizes n_l -> n_{l+1}): W_l (n_l x n_{l+1}, column-major) then b_l (n_{l+1}).
// Batch convention: rows are samples. Y_{l+1} = relu(Y_l W_l + 1 b_l^T), no ReLU after the last layer.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace aida::models {

class MlpLayout {
 public:
  explicit MlpLayout(std::vector<int> sizes);
  const std::vector<int>& sizes() const { return sizes_; }
  int num_layers() const { return static_cast<int>(sizes_.size()) - 1; }
  Eigen::Index num_parameters() const { return total_; }
  Eigen::Index weight_offset(int l) const { return weight_offset_[l]; }
  Eigen::Index bias_offset(int l) const { return weight_offset_[l] + static_cast<Eigen::Index>(sizes_[l]) * sizes_[l + 1]; }

 private:
  std::vector<int> sizes_;
  std::vector<Eigen::Index> weight_offset_;
  Eigen::Index total_ = 0;
};

template <typename T>
using MatrixX = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

// The arithmetic of a network's training passes: double is the one checked against the oracles (finite
// differences, Jets); float, as the authors' PyTorch code trains, halves the cost of the GEMMs that
// dominate an epoch and is checked against double.
enum class Precision { kDouble, kFloat };

// Forward pass. `activations` (optional) receives the input and every layer's output (post-ReLU for hidden
// layers), which the backward pass needs.
template <typename T>
void MlpForward(const MlpLayout& layout, const T* theta, const MatrixX<T>& input, MatrixX<T>& output,
                std::vector<MatrixX<T>>* activations = nullptr) {
  // With `activations`, every layer writes into its slot (buffers are reused when the caller keeps the
  // vector between calls); without, two local buffers alternate.
  std::vector<MatrixX<T>> local;
  std::vector<MatrixX<T>>& acts = activations ? *activations : local;
  acts.resize(layout.num_layers() + 1);
  acts[0] = input;
  for (int l = 0; l < layout.num_layers(); ++l) {
    const int n_in = layout.sizes()[l], n_out = layout.sizes()[l + 1];
    const Eigen::Map<const MatrixX<T>> w(theta + layout.weight_offset(l), n_in, n_out);
    const Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>> b(theta + layout.bias_offset(l), n_out);
    MatrixX<T>& next = acts[l + 1];
    // The bias first and the product accumulated into it: one pass fewer than assigning the product (which
    // zeroes its destination) and adding the bias after.
    next = b.replicate(acts[l].rows(), 1);
    next.noalias() += acts[l] * w;
    if (l + 1 < layout.num_layers()) next = next.cwiseMax(T(0));
  }
  output = acts.back();
}

// Backward pass: given dL/d(output) (rows = samples) and the forward activations, accumulates dL/dtheta
// into `gradient` and returns dL/d(input) in `input_gradient` when non-null.
// Instantiated for double (checked against finite differences and Jets) and float (fast BC training).
template <typename S>
void MlpBackward(const MlpLayout& layout, const S* theta, const std::vector<MatrixX<S>>& activations,
                 const MatrixX<S>& output_gradient, S* gradient, MatrixX<S>* input_gradient = nullptr);

// Glorot-uniform weights and zero biases from a seeded generator (deterministic across platforms).
Eigen::VectorXd InitialiseMlp(const MlpLayout& layout, std::uint64_t seed);

}  // namespace aida::models
