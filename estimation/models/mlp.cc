#include "models/mlp.h"
#include "core/random.h"

#include <cmath>
#include <random>

namespace aida::models {

MlpLayout::MlpLayout(std::vector<int> sizes) : sizes_(std::move(sizes)) {
  for (int l = 0; l + 1 < static_cast<int>(sizes_.size()); ++l) {
    weight_offset_.push_back(total_);
    total_ += static_cast<Eigen::Index>(sizes_[l]) * sizes_[l + 1] + sizes_[l + 1];
  }
}

template <typename S>
void MlpBackward(const MlpLayout& layout, const S* theta, const std::vector<MatrixX<S>>& activations,
                 const MatrixX<S>& output_gradient, S* gradient, MatrixX<S>* input_gradient) {
  // delta_l = dL/d(pre-activation of layer l); for hidden layers multiply by relu'(.) = [y > 0].
  MatrixX<S> delta = output_gradient;
  for (int l = layout.num_layers() - 1; l >= 0; --l) {
    const int n_in = layout.sizes()[l], n_out = layout.sizes()[l + 1];
    const MatrixX<S>& x = activations[l];
    Eigen::Map<MatrixX<S>> gw(gradient + layout.weight_offset(l), n_in, n_out);
    Eigen::Map<Eigen::Matrix<S, 1, Eigen::Dynamic>> gb(gradient + layout.bias_offset(l), n_out);
    gw.noalias() += x.transpose() * delta;
    gb += delta.colwise().sum();
    if (l == 0 && !input_gradient) break;
    const Eigen::Map<const MatrixX<S>> w(theta + layout.weight_offset(l), n_in, n_out);
    MatrixX<S> back = delta * w.transpose();
    if (l > 0) {
      back.array() *= (x.array() > S(0)).template cast<S>();
      delta.swap(back);
    } else {
      *input_gradient = std::move(back);
    }
  }
}

template void MlpBackward<double>(const MlpLayout&, const double*, const std::vector<MatrixX<double>>&,
                                  const MatrixX<double>&, double*, MatrixX<double>*);
template void MlpBackward<float>(const MlpLayout&, const float*, const std::vector<MatrixX<float>>&, const MatrixX<float>&,
                                 float*, MatrixX<float>*);

Eigen::VectorXd InitialiseMlp(const MlpLayout& layout, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(layout.num_parameters());
  for (int l = 0; l < layout.num_layers(); ++l) {
    const int n_in = layout.sizes()[l], n_out = layout.sizes()[l + 1];
    const double limit = std::sqrt(6.0 / (n_in + n_out));
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(n_in) * n_out; ++i) {
      theta[layout.weight_offset(l) + i] = limit * (2.0 * Uniform01(rng) - 1.0);
    }
  }
  return theta;
}

}  // namespace aida::models
