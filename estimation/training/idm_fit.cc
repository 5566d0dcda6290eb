#include "training/idm_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>

#include "core/error.h"
#include "core/number_text.h"
#include "features/car_following_features.h"

namespace aida::training {
namespace {

constexpr int kNumParameters = 5;  // log v0, log tau, log d0, log a_max, log b
constexpr const char* kNames[kNumParameters] = {"v0", "tau", "d0", "a_max", "b"};
constexpr std::array<double, kNumParameters> kLower = {0.5, 0.05, 0.01, 0.01, 0.05};
constexpr std::array<double, kNumParameters> kUpper = {60.0, 10.0, 20.0, 10.0, 20.0};
using features::kStep_s;
constexpr double kMinSimulatedGap_m = 0.1;

// Residuals of a block of samples (one cost function per block keeps Ceres' bookkeeping small).
class IdmBlockResidual {
 public:
  IdmBlockResidual(const IdmSample* samples, int count) : samples_(samples), count_(count) {}

  template <typename T>
  bool operator()(const T* const log_theta, T* residuals) const {
    using std::exp;
    const T v0 = exp(log_theta[0]), tau = exp(log_theta[1]), d0 = exp(log_theta[2]), a_max = exp(log_theta[3]),
            b = exp(log_theta[4]);
    for (int i = 0; i < count_; ++i) {
      const IdmSample& s = samples_[i];
      const T a = models::IdmAcceleration(T(s.speed_mps), T(s.gap_m), T(s.rel_speed_mps), v0, tau, d0, a_max, b);
      residuals[i] = T(s.accel_mps2) - models::RealisedAcceleration(a, T(s.speed_mps), kStep_s);
    }
    return true;
  }

 private:
  const IdmSample* samples_;
  int count_;
};

constexpr int kBlock = 64;

// The closed-loop follower (see the header), its gap at every step; templated for the Jets.
template <typename T>
void SimulatedGaps(const IdmTrajectory& r, const T* log_theta, T* gaps) {
  using std::exp;
  const T v0 = exp(log_theta[0]), tau = exp(log_theta[1]), d0 = exp(log_theta[2]), a_max = exp(log_theta[3]), b = exp(log_theta[4]);
  T s = T(r.ego_s_m[0]), v = T(r.initial_speed_mps);
  const std::size_t n = r.gap_m.size();
  for (std::size_t t = 0; t < n; ++t) {
    // Gap: the recorded one corrected by how far the simulated ego is from the recorded ego.
    const T gap = T(r.gap_m[t]) - (s - T(r.ego_s_m[t]));
    gaps[t] = gap;
    if (t + 1 == n) break;
    const T d = gap < T(kMinSimulatedGap_m) ? T(kMinSimulatedGap_m) : gap;
    const T a = models::IdmAcceleration(v, d, T(r.lead_speed_mps[t]) - v, v0, tau, d0, a_max, b);
    if (v + a * kStep_s >= T(0)) {
      s += v * kStep_s + T(0.5 * kStep_s * kStep_s) * a;
      v += a * kStep_s;
    } else {
      s += v * v / (T(-2) * a);  // stops within the step
      v = T(0);
    }
  }
}

class TrajectoryResidual {
 public:
  explicit TrajectoryResidual(const IdmTrajectory* r) : r_(r) {}
  template <typename T>
  bool operator()(const T* const log_theta, T* residuals) const {
    SimulatedGaps(*r_, log_theta, residuals);
    for (std::size_t t = 0; t < r_->gap_m.size(); ++t) residuals[t] -= T(r_->gap_m[t]);
    return true;
  }

 private:
  const IdmTrajectory* r_;
};

ceres::LossFunction* MakeLoss(const IdmFitOptions& o) {
  switch (o.loss) {
    case IdmLoss::kHuber:
      return new ceres::HuberLoss(o.loss_scale);
    case IdmLoss::kCauchy:
      return new ceres::CauchyLoss(o.loss_scale);
    case IdmLoss::kGaussian:
      break;
  }
  return nullptr;
}

models::IdmParameters ToParameters(const double* v) {
  models::IdmParameters p;
  p.desired_speed_mps = v[0];
  p.time_headway_s = v[1];
  p.min_gap_m = v[2];
  p.max_accel_mps2 = v[3];
  p.comfort_decel_mps2 = v[4];
  return p;
}

std::array<double, kNumParameters> LogParameters(const models::IdmParameters& p) {
  return {std::log(p.desired_speed_mps), std::log(p.time_headway_s), std::log(p.min_gap_m), std::log(p.max_accel_mps2),
          std::log(p.comfort_decel_mps2)};
}

// Solves `problem` over `log_theta` within the bounds; fills parameters, convergence and bounds, then the
// standard errors from the covariance scaled by `residual_variance()` (called once the parameters are set).
void Solve(ceres::Problem& problem, std::array<double, kNumParameters>& log_theta, IdmFitResult& result,
           const std::function<double()>& residual_variance) {
  for (int k = 0; k < kNumParameters; ++k) {
    problem.SetParameterLowerBound(log_theta.data(), k, std::log(kLower[k]));
    problem.SetParameterUpperBound(log_theta.data(), k, std::log(kUpper[k]));
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-10;
  options.parameter_tolerance = 1e-10;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.iterations = static_cast<int>(summary.iterations.size());
  std::array<double, kNumParameters> theta;
  for (int k = 0; k < kNumParameters; ++k) {
    theta[k] = std::exp(log_theta[k]);
    if (std::abs(log_theta[k] - std::log(kLower[k])) < 1e-6 || std::abs(log_theta[k] - std::log(kUpper[k])) < 1e-6) {
      result.on_bounds.push_back(kNames[k]);
    }
  }
  result.parameters = ToParameters(theta.data());
  const double variance = residual_variance();
  ceres::Covariance::Options cov_options;
  cov_options.num_threads = 1;
  ceres::Covariance covariance(cov_options);
  std::vector<std::pair<const double*, const double*>> blocks = {{log_theta.data(), log_theta.data()}};
  std::array<double, kNumParameters * kNumParameters> cov{};
  if (covariance.Compute(blocks, &problem) && covariance.GetCovarianceBlock(log_theta.data(), log_theta.data(), cov.data())) {
    std::array<double, kNumParameters> se;
    for (int k = 0; k < kNumParameters; ++k) se[k] = theta[k] * std::sqrt(std::max(0.0, variance * cov[k * kNumParameters + k]));
    result.standard_errors = ToParameters(se.data());
    result.covariance_ok = true;
  }
}

// sigma and the Gaussian log-likelihood per sample of `p` on the one-step samples: sigma the residuals' RMS
// (the maximum-likelihood value), or with `robust` 1.4826 times their median absolute value, which a few
// steps at near-zero tracked gaps, where (s*/d)^2 explodes, cannot inflate.
void OneStepNoise(const std::vector<IdmSample>& samples, const models::IdmParameters& p, bool robust, IdmFitResult& result) {
  std::vector<double> residuals;
  residuals.reserve(samples.size());
  double sum = 0;
  for (const IdmSample& s : samples) {
    const double a = models::IdmAcceleration(p, s.speed_mps, s.gap_m, s.rel_speed_mps);
    residuals.push_back(s.accel_mps2 - models::RealisedAcceleration(a, s.speed_mps, kStep_s));
    sum += residuals.back() * residuals.back();
  }
  double variance = sum / static_cast<double>(std::max<std::size_t>(1, samples.size()));
  if (robust && !residuals.empty()) {
    for (double& r : residuals) r = std::abs(r);
    std::nth_element(residuals.begin(), residuals.begin() + static_cast<std::ptrdiff_t>(residuals.size() / 2), residuals.end());
    const double scale = 1.4826 * residuals[residuals.size() / 2];
    variance = scale * scale;
  }
  result.noise_sd_mps2 = std::sqrt(variance);
  result.mean_log_likelihood = -0.5 * std::log(2.0 * M_PI * variance) - 0.5;
}

}  // namespace

IdmFitResult FitIdm(const std::vector<IdmSample>& samples, const IdmFitOptions& o) {
  std::array<double, kNumParameters> log_theta = LogParameters(o.initial);
  ceres::Problem problem;
  const int n = static_cast<int>(samples.size());
  for (int begin = 0; begin < n; begin += kBlock) {
    const int count = std::min(kBlock, n - begin);
    ceres::CostFunction* cost;
    if (count == kBlock) {
      cost = new ceres::AutoDiffCostFunction<IdmBlockResidual, kBlock, kNumParameters>(new IdmBlockResidual(samples.data() + begin, count));
    } else {
      cost = new ceres::AutoDiffCostFunction<IdmBlockResidual, ceres::DYNAMIC, kNumParameters>(new IdmBlockResidual(samples.data() + begin, count),
                                                                                              count);
    }
    problem.AddResidualBlock(cost, MakeLoss(o), log_theta.data());
  }
  IdmFitResult result;
  Solve(problem, log_theta, result, [&] {
    OneStepNoise(samples, result.parameters, o.loss != IdmLoss::kGaussian, result);
    return result.noise_sd_mps2 * result.noise_sd_mps2;
  });
  return result;
}

IdmFitResult FitIdmTrajectories(const std::vector<IdmTrajectory>& trajectories, const std::vector<IdmSample>& samples, const IdmFitOptions& o) {
  std::array<double, kNumParameters> log_theta = LogParameters(o.initial);
  ceres::Problem problem;
  long steps = 0;
  for (const IdmTrajectory& t : trajectories) {
    AIDA_ASSERT(t.ego_s_m.size() == t.gap_m.size() && t.lead_speed_mps.size() == t.gap_m.size(), "trajectory sizes");
    if (t.gap_m.size() < 2) continue;
    steps += static_cast<long>(t.gap_m.size());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TrajectoryResidual, ceres::DYNAMIC, kNumParameters>(
                                 new TrajectoryResidual(&t), static_cast<int>(t.gap_m.size())),
                             MakeLoss(o), log_theta.data());
  }
  IdmFitResult result;
  Solve(problem, log_theta, result, [&] {
    double sum = 0;
    for (const IdmTrajectory& t : trajectories) {
      const std::vector<double> gaps = SimulateIdmGaps(t, result.parameters);
      for (std::size_t i = 0; i < gaps.size(); ++i) sum += (gaps[i] - t.gap_m[i]) * (gaps[i] - t.gap_m[i]);
    }
    const double variance = sum / static_cast<double>(std::max(1L, steps));
    result.spacing_rmse_m = std::sqrt(variance);
    OneStepNoise(samples, result.parameters, true, result);
    return variance;
  });
  return result;
}

std::vector<double> SimulateIdmGaps(const IdmTrajectory& t, const models::IdmParameters& p) {
  const std::array<double, kNumParameters> log_theta = LogParameters(p);
  std::vector<double> gaps(t.gap_m.size());
  if (!gaps.empty()) SimulatedGaps(t, log_theta.data(), gaps.data());
  return gaps;
}

IdmFitOptions ParseIdmLoss(const std::string& spec, const std::string& field) {
  IdmFitOptions o;
  if (spec == "gaussian") return o;
  const std::size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::optional<double> scale = colon == std::string::npos ? std::nullopt : ParseFiniteNumber(std::string_view(spec).substr(colon + 1));
  if ((kind != "huber" && kind != "cauchy") || !scale || *scale <= 0) {
    throw InputError({"", 0, field}, "'" + spec + "': expected gaussian, huber:DELTA or cauchy:DELTA with DELTA > 0");
  }
  o.loss = kind == "huber" ? IdmLoss::kHuber : IdmLoss::kCauchy;
  o.loss_scale = *scale;
  return o;
}

}  // namespace aida::training
