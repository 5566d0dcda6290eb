#include "models/action_gmm.h"
#include "core/random.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <thread>

namespace aida::models {
namespace {

constexpr double kLogSqrt2Pi = 0.91893853320467274178;

double LogNormalPdf(double x, double mean, double variance) {
  const double z = x - mean;
  return -0.5 * z * z / variance - 0.5 * std::log(variance) - kLogSqrt2Pi;
}

// The data as distinct values with their counts: rounded to `quantum` (> 0) or exact (0).
struct WeightedData {
  Eigen::ArrayXd x, w;
  double total = 0;  // sum of w = the number of data points
};

WeightedData Compress(const std::vector<double>& data, double quantum) {
  std::vector<double> v = data;
  if (quantum > 0) {
    for (double& a : v) a = quantum * std::round(a / quantum);
  }
  std::sort(v.begin(), v.end());
  std::vector<double> values, counts;
  for (double a : v) {
    if (values.empty() || a != values.back()) {
      values.push_back(a);
      counts.push_back(0);
    }
    counts.back() += 1;
  }
  WeightedData d;
  d.x = Eigen::Map<const Eigen::ArrayXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  d.w = Eigen::Map<const Eigen::ArrayXd>(counts.data(), static_cast<Eigen::Index>(counts.size()));
  d.total = static_cast<double>(data.size());
  return d;
}

// Index of the value that a draw u in [0, total) lands on, values weighted by `weight`.
Eigen::Index WeightedPick(const Eigen::ArrayXd& weight, double u) {
  const Eigen::Index n = weight.size();
  Eigen::Index pick = 0;
  for (; pick + 1 < n && u >= weight[pick]; ++pick) u -= weight[pick];
  return pick;
}

// k-means++ seeding over the data points (each distinct value counted w times): the first centre uniform over
// points, the next ones with probability proportional to w D(x)^2.
std::vector<double> KMeansPlusPlus(const WeightedData& d, int k, std::mt19937_64& rng) {
  std::vector<double> centres = {d.x[WeightedPick(d.w, Uniform01(rng) * d.total)]};
  Eigen::ArrayXd d2 = (d.x - centres[0]).square();
  while (static_cast<int>(centres.size()) < k) {
    const Eigen::ArrayXd mass = d.w * d2;
    const double total = mass.sum();
    const double c = total > 0 ? d.x[WeightedPick(mass, Uniform01(rng) * total)]  // all points on centres: pick any
                               : d.x[WeightedPick(d.w, Uniform01(rng) * d.total)];
    centres.push_back(c);
    d2 = d2.min((d.x - c).square());
  }
  return centres;
}

GmmFit RunEm(const WeightedData& d, const std::vector<double>& centres, const GmmOptions& options) {
  const int k = static_cast<int>(centres.size());
  const Eigen::Index n = d.x.size();
  const Eigen::ArrayXd& x = d.x;
  const Eigen::ArrayXd& w = d.w;
  GaussianMixture1d m;
  m.means = Eigen::Map<const Eigen::VectorXd>(centres.data(), k);
  m.weights = Eigen::VectorXd::Constant(k, 1.0 / k);
  const double data_mean = (w * x).sum() / d.total;
  const double var = std::max(options.min_variance, (w * (x - data_mean).square()).sum() / d.total);
  m.variances = Eigen::VectorXd::Constant(k, var / (k * k) + options.min_variance);
  // One column of log w_c N(x; mu_c, var_c) per component, then responsibilities in place; column by column
  // so that every operation is a vectorised pass over contiguous values.
  Eigen::ArrayXXd resp(n, k);
  Eigen::ArrayXd row_max(n), row_sum(n), weighted(n);
  GmmFit fit;
  double previous = -1e300;
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    for (int c = 0; c < k; ++c) {
      const double constant = std::log(m.weights[c]) - 0.5 * std::log(m.variances[c]) - kLogSqrt2Pi;
      resp.col(c) = constant - (0.5 / m.variances[c]) * (x - m.means[c]).square();
      row_max = c == 0 ? Eigen::ArrayXd(resp.col(0)) : row_max.max(resp.col(c));
    }
    row_sum.setZero();
    for (int c = 0; c < k; ++c) {
      resp.col(c) = (resp.col(c) - row_max).exp();
      row_sum += resp.col(c);
    }
    const double log_likelihood = (w * (row_max + row_sum.log())).sum();
    fit.iterations = iter + 1;
    fit.log_likelihood = log_likelihood;
    if (std::abs(log_likelihood - previous) <= options.tolerance * std::abs(log_likelihood)) {
      fit.converged = true;
      break;
    }
    previous = log_likelihood;
    const Eigen::ArrayXd scale = w / row_sum;  // weight of each value over its normaliser
    for (int c = 0; c < k; ++c) {
      weighted = resp.col(c) * scale;
      const double nk = weighted.sum();
      if (nk < 1e-12) {  // empty component: leave it where it is with a negligible weight
        m.weights[c] = 1e-12;
        continue;
      }
      const double mu = (weighted * x).sum() / nk;
      m.means[c] = mu;
      m.variances[c] = std::max(options.min_variance, (weighted * (x - mu).square()).sum() / nk);
      m.weights[c] = nk / d.total;
    }
    m.weights /= m.weights.sum();
  }
  // Sort components by mean so discrete actions are ordered from braking to accelerating.
  std::vector<int> order(k);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return m.means[a] < m.means[b]; });
  fit.mixture.weights.resize(k);
  fit.mixture.means.resize(k);
  fit.mixture.variances.resize(k);
  for (int c = 0; c < k; ++c) {
    fit.mixture.weights[c] = m.weights[order[c]];
    fit.mixture.means[c] = m.means[order[c]];
    fit.mixture.variances[c] = m.variances[order[c]];
  }
  fit.bic = -2.0 * fit.log_likelihood + (3.0 * k - 1.0) * std::log(d.total);
  return fit;
}

GmmFit FitCompressed(const WeightedData& d, int num_components, std::uint64_t seed, const GmmOptions& options) {
  std::mt19937_64 rng(seed);
  GmmFit best;
  best.log_likelihood = -1e300;
  for (int r = 0; r < std::max(1, options.restarts); ++r) {
    GmmFit fit = RunEm(d, KMeansPlusPlus(d, num_components, rng), options);
    if (fit.log_likelihood > best.log_likelihood) best = std::move(fit);
  }
  return best;
}

}  // namespace

double GaussianMixture1d::LogDensity(double x) const {
  double max_log = -1e300;
  Eigen::VectorXd terms(num_components());
  for (Eigen::Index c = 0; c < num_components(); ++c) {
    terms[c] = std::log(weights[c]) + LogNormalPdf(x, means[c], variances[c]);
    max_log = std::max(max_log, terms[c]);
  }
  return max_log + std::log((terms.array() - max_log).exp().sum());
}

int GaussianMixture1d::MostProbableComponent(double x) const {
  int best = 0;
  double best_log = -1e300;
  for (Eigen::Index c = 0; c < num_components(); ++c) {
    const double l = std::log(weights[c]) + LogNormalPdf(x, means[c], variances[c]);
    if (l > best_log) {
      best_log = l;
      best = static_cast<int>(c);
    }
  }
  return best;
}

int GaussianMixture1d::NearestMeanComponent(double x) const {
  Eigen::Index best = 0;
  (means.array() - x).abs().minCoeff(&best);
  return static_cast<int>(best);
}

GmmFit FitGaussianMixture(const std::vector<double>& data, int num_components, std::uint64_t seed,
                          const GmmOptions& options) {
  return FitCompressed(Compress(data, options.quantum), num_components, seed, options);
}

BicSelection SelectByBic(const std::vector<double>& data, int k_min, int k_max, std::uint64_t seed,
                         const GmmOptions& options) {
  const WeightedData d = Compress(data, options.quantum);
  const int count = std::max(0, k_max - k_min + 1);
  std::vector<GmmFit> fits(count);
  const int threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, std::max(1, count));
  const auto fit_every = [&](int first) {
    for (int i = first; i < count; i += threads) fits[i] = FitCompressed(d, k_min + i, seed + static_cast<std::uint64_t>(k_min + i), options);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(fit_every, t);
  fit_every(0);
  for (std::thread& t : pool) t.join();
  BicSelection s;
  for (int i = 0; i < count; ++i) {
    s.candidates.push_back(k_min + i);
    s.bic.push_back(fits[i].bic);
    if (i == 0 || fits[i].bic < s.best.bic) {
      s.best = std::move(fits[i]);
      s.best_index = i;
    }
  }
  return s;
}

}  // namespace aida::models
