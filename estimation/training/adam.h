// Adam with decoupled weight decay (AdamW, Loshchilov & Hutter 2019) and gradient-norm clipping:
//   g <- g * min(1, c / |g|);  m <- b1 m + (1-b1) g;  v <- b2 v + (1-b2) g^2;
//   theta <- theta - lr [ m_hat / (sqrt(v_hat) + eps) + wd theta ],  m_hat = m/(1-b1^t), v_hat = v/(1-b2^t).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace aida::training {

struct AdamOptions {
  double learning_rate = 1e-3;
  double beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
  double weight_decay = 0.0;
  double clip_norm = 10.0;  // <= 0 disables clipping
  // Per-parameter multiplier of the learning rate (empty: 1 for all), e.g. AIDA's smaller flow rate.
  Eigen::VectorXd learning_rate_scale;
};

class AdamW {
 public:
  AdamW(Eigen::Index num_parameters, AdamOptions options)
      : options_(options), m_(Eigen::VectorXd::Zero(num_parameters)), v_(Eigen::VectorXd::Zero(num_parameters)) {}

  // Updates theta in place; `gradient` is clipped in place. Returns the gradient norm before clipping.
  double Step(Eigen::Ref<Eigen::VectorXd> theta, Eigen::Ref<Eigen::VectorXd> gradient) {
    const double norm = gradient.norm();
    if (options_.clip_norm > 0 && norm > options_.clip_norm) gradient *= options_.clip_norm / norm;
    ++t_;
    m_ = options_.beta1 * m_ + (1 - options_.beta1) * gradient;
    v_ = options_.beta2 * v_ + (1 - options_.beta2) * gradient.cwiseProduct(gradient);
    const double c1 = 1 - std::pow(options_.beta1, t_), c2 = 1 - std::pow(options_.beta2, t_);
    const auto step = (m_.array() / c1) / ((v_.array() / c2).sqrt() + options_.epsilon) + options_.weight_decay * theta.array();
    if (options_.learning_rate_scale.size() == 0) {
      theta.array() -= options_.learning_rate * step;
    } else {
      theta.array() -= options_.learning_rate * options_.learning_rate_scale.array() * step;
    }
    return norm;
  }

 private:
  AdamOptions options_;
  Eigen::VectorXd m_, v_;
  int t_ = 0;
};

}  // namespace aida::training
