// A gated recurrent unit over batches of padded sequences (Cho et al. 2014; PyTorch's gate convention):
//   r = sigma(x W_ir + b_ir + h W_hr + b_hr),  z = sigma(x W_iz + b_iz + h W_hz + b_hz),
//   n = tanh(x W_in + b_in + r * (h W_hn + b_hn)),  h' = (1 - z) * n + z * h,
// with a learned initial state h_{-1} = h0. Sequences of unequal length are masked: where mask_t = 0 the
// state is carried unchanged. Forward is templated on the scalar; the hand-written backward pass (BPTT) is
// instantiated for double (checked against finite differences and a Jet directional derivative) and float
// (training, checked against double).
//
// Flat layout: W_i (I x 3H), W_h (H x 3H), b_i (3H), b_h (3H), h0 (H); gate blocks ordered r, z, n.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <type_traits>
#include <vector>

#include "models/mlp.h"

namespace aida::models {

class GruLayout {
 public:
  GruLayout(int input_size, int hidden_size) : input_(input_size), hidden_(hidden_size) {}
  int input_size() const { return input_; }
  int hidden_size() const { return hidden_; }
  Eigen::Index w_i() const { return 0; }
  Eigen::Index w_h() const { return static_cast<Eigen::Index>(input_) * 3 * hidden_; }
  Eigen::Index b_i() const { return w_h() + static_cast<Eigen::Index>(hidden_) * 3 * hidden_; }
  Eigen::Index b_h() const { return b_i() + 3 * hidden_; }
  Eigen::Index h0() const { return b_h() + 3 * hidden_; }
  Eigen::Index num_parameters() const { return h0() + hidden_; }

 private:
  int input_, hidden_;
};

// Intermediate values of one step, kept for the backward pass.
template <typename S>
struct GruStepCache {
  MatrixX<S> h_prev, r, z, n, c_n;  // c_n = h W_hn + b_hn
};

template <typename T>
T Sigmoid(const T& x) {
  using std::exp;
  return T(1) / (T(1) + exp(-x));
}

// One batched step: h (B x H) -> h' given inputs x (B x I) and mask (B, 1 = step exists).
template <typename T>
void GruStep(const GruLayout& L, const T* theta, const MatrixX<T>& x, const Eigen::Matrix<T, Eigen::Dynamic, 1>& mask,
             const MatrixX<T>& h, MatrixX<T>& h_next, GruStepCache<T>* cache = nullptr) {
  using std::tanh;
  const int H = L.hidden_size();
  const Eigen::Map<const MatrixX<T>> w_i(theta + L.w_i(), L.input_size(), 3 * H), w_h(theta + L.w_h(), H, 3 * H);
  const Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>> b_i(theta + L.b_i(), 3 * H), b_h(theta + L.b_h(), 3 * H);
  MatrixX<T> a = x * w_i;
  a.rowwise() += b_i;
  MatrixX<T> c = h * w_h;
  c.rowwise() += b_h;
  if constexpr (std::is_floating_point_v<T>) {
    // Vectorised: Eigen's exp is SIMD for double and float, its tanh is not for double; tanh(v) =
    // 2 sigmoid(2v) - 1, which saturates correctly at both ends (exp(-2v) -> inf gives -1, -> 0 gives 1).
    // Each gate block is B x H contiguous values, taken as one flat array so the exponential runs in
    // packets over all of it (as a B x H block, every column of B values would end in a scalar tail).
    GruStepCache<T> local;
    GruStepCache<T>& k = cache ? *cache : local;
    const Eigen::Index B = h.rows(), BH = B * H;
    using Flat = Eigen::Array<T, Eigen::Dynamic, 1>;
    const auto flat = [BH](MatrixX<T>& m) { return Eigen::Map<Flat>(m.data(), BH); };
    k.r = a.leftCols(H) + c.leftCols(H);
    k.z = a.middleCols(H, H) + c.middleCols(H, H);
    k.c_n = c.rightCols(H);
    flat(k.r) = (T(1) + (-flat(k.r)).exp()).inverse();
    flat(k.z) = (T(1) + (-flat(k.z)).exp()).inverse();
    k.n = a.rightCols(H) + k.r.cwiseProduct(k.c_n);
    flat(k.n) = T(2) * (T(1) + (T(-2) * flat(k.n)).exp()).inverse() - T(1);
    if (cache) k.h_prev = h;
    h_next = (k.n.array() + k.z.array() * (h.array() - k.n.array())).matrix();  // (1 - z) n + z h
  } else {
    const MatrixX<T> r = (a.leftCols(H) + c.leftCols(H)).unaryExpr([](const T& v) { return Sigmoid(v); });
    const MatrixX<T> z = (a.middleCols(H, H) + c.middleCols(H, H)).unaryExpr([](const T& v) { return Sigmoid(v); });
    const MatrixX<T> n = (a.rightCols(H) + r.cwiseProduct(c.rightCols(H))).unaryExpr([](const T& v) { return tanh(v); });
    h_next = (MatrixX<T>::Ones(z.rows(), H) - z).cwiseProduct(n) + z.cwiseProduct(h);
  }
  // Where the step does not exist (mask 0) the state is carried.
  for (Eigen::Index b = 0; b < h.rows(); ++b) {
    if (mask[b] == T(0)) h_next.row(b) = h.row(b);
  }
}

// Initial state of a batch: h0 repeated.
template <typename T>
MatrixX<T> GruInitialState(const GruLayout& L, const T* theta, Eigen::Index batch) {
  const Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>> h0(theta + L.h0(), L.hidden_size());
  return h0.replicate(batch, 1);
}

// Backward through one step: given dL/dh' (B x H), accumulates parameter gradients and returns dL/dh.
// `x` and `mask` are the step's inputs.
template <typename S>
MatrixX<S> GruStepBackward(const GruLayout& L, const S* theta, const MatrixX<S>& x, const Eigen::Matrix<S, Eigen::Dynamic, 1>& mask,
                           const GruStepCache<S>& cache, const MatrixX<S>& dh_next, S* gradient);

// Gradient of the initial state: adds the column sums of dL/dh_{-1} to the h0 block.
template <typename S>
void GruInitialStateBackward(const GruLayout& L, const MatrixX<S>& dh_initial, S* gradient) {
  Eigen::Map<Eigen::Matrix<S, 1, Eigen::Dynamic>>(gradient + L.h0(), L.hidden_size()) += dh_initial.colwise().sum();
}

// PyTorch-style uniform(-1/sqrt(H), 1/sqrt(H)) initialisation, h0 = 0, seeded.
Eigen::VectorXd InitialiseGru(const GruLayout& layout, std::uint64_t seed);

}  // namespace aida::models
