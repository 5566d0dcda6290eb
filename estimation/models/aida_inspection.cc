#include "models/aida_inspection.h"

#include <cmath>
#include <limits>

#include "models/agent.h"
#include "models/belief_filter.h"

namespace aida::models {
namespace {

// m(o) and alpha(o) of the flow, as one output vector [m, alpha].
Eigen::VectorXd FlowOutput(const AidaLayout& layout, const AidaPlan& plan, const Eigen::VectorXd& o) {
  MatrixX<double> out;
  MlpForward<double>(layout.flow_layout(), plan.masked_flow.data(), MatrixX<double>(o.transpose()), out);
  return out.row(0).transpose();
}

}  // namespace

Eigen::VectorXd InverseFlow(const AidaLayout& layout, const AidaPlan& plan, const Eigen::VectorXd& x) {
  if (!layout.has_flow()) return x;
  const int D = layout.obs_dim;
  Eigen::VectorXd o = Eigen::VectorXd::Zero(D);
  // m_i and alpha_i depend on o_<i only, so after pass i the first i + 1 coordinates are final.
  for (int i = 0; i < D; ++i) {
    const Eigen::VectorXd out = FlowOutput(layout, plan, o);
    o[i] = x[i] * std::exp(out[D + i]) + out[i];
  }
  return o;
}

Eigen::VectorXd ObservationLogDensities(const AidaLayout& layout, const AidaPlan& plan, const Eigen::VectorXd& o) {
  const int D = layout.obs_dim;
  Eigen::VectorXd x = o;
  double log_det = 0;
  if (layout.has_flow()) {
    const Eigen::VectorXd out = FlowOutput(layout, plan, o);
    x = (o - out.head(D)).cwiseProduct((-out.tail(D)).array().exp().matrix());
    log_det = -out.tail(D).sum();
  }
  Eigen::VectorXd phi(NumQuadraticFeatures(D));
  QuadraticFeatures(x, phi);
  return (plan.quadratic * phi).array() + log_det;
}

double LogPreferredDensity(const AidaLayout& layout, const AidaPlan& plan, const Eigen::VectorXd& o) {
  return LogSumExp<double>(ObservationLogDensities(layout, plan, o) + plan.log_preference);
}

std::vector<ObservationSample> SampleObservations(const AidaLayout& layout, const AidaPlan& plan, int per_state,
                                                  std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  const int D = layout.obs_dim;
  std::vector<ObservationSample> samples;
  samples.reserve(static_cast<std::size_t>(per_state) * layout.num_states);
  Eigen::VectorXd z(D);
  for (int s = 0; s < layout.num_states; ++s) {
    for (int k = 0; k < per_state; ++k) {
      for (int i = 0; i < D; ++i) z[i] = normal(rng);
      ObservationSample sample;
      sample.state = s;
      sample.observation = InverseFlow(layout, plan, plan.means.col(s) + plan.cholesky[s] * z);
      const Eigen::VectorXd log_o = ObservationLogDensities(layout, plan, sample.observation);
      const Eigen::VectorXd belief = (log_o.array() - LogSumExp<double>(log_o)).exp().matrix();
      (plan.q1().transpose() * belief).maxCoeff(&sample.action);
      sample.log_preference = LogSumExp<double>(log_o + plan.log_preference);
      samples.push_back(std::move(sample));
    }
  }
  return samples;
}

Eigen::VectorXd PreferredObservation(const AidaLayout& layout, const AidaPlan& plan) {
  const int D = layout.obs_dim;
  const auto f = [&](const Eigen::VectorXd& o) { return LogPreferredDensity(layout, plan, o); };
  Eigen::VectorXd best;
  double best_value = -std::numeric_limits<double>::infinity();
  for (int s = 0; s < layout.num_states; ++s) {
    Eigen::VectorXd o = InverseFlow(layout, plan, plan.means.col(s));
    double value = f(o), step = 0.1;
    for (int iteration = 0; iteration < 200 && step > 1e-8; ++iteration) {
      Eigen::VectorXd g(D);
      for (int i = 0; i < D; ++i) {
        Eigen::VectorXd up = o, down = o;
        up[i] += 1e-5;
        down[i] -= 1e-5;
        g[i] = (f(up) - f(down)) / 2e-5;
      }
      if (g.norm() < 1e-9) break;
      // Backtracking: halve the step until the objective increases, then try a longer step next time.
      while (step > 1e-8) {
        const Eigen::VectorXd candidate = o + step * g / g.norm();
        const double v = f(candidate);
        if (v > value) {
          o = candidate;
          value = v;
          step *= 1.5;
          break;
        }
        step *= 0.5;
      }
    }
    if (value > best_value) {
      best_value = value;
      best = o;
    }
  }
  return best;
}

}  // namespace aida::models
