// Action discretisation (paper Sec. V-B, DESIGN.md sec. 4): a 1-D Gaussian mixture on training
// accelerations fitted by EM, the number of components chosen by BIC. A step's discrete action is the
// component with the nearest mean (ActionLabelRule::kNearestMean, the default) or its most probable component
// (kMostProbable, DESIGN.md's rule and ours until 2026-12-21); a discrete action maps back to its component mean.
//
// Why two rules: the paper does not say how a step is labelled, and the most probable component of a
// mixture with components of unequal width is not monotone in the acceleration: far in a narrow component's
// tail a wider one is more probable, whatever its mean. Measured on the default data (K = 7 by BIC, means
// -1.2 .. +0.31 m/s^2): every test step accelerating harder than +1 m/s^2 (356) is labelled with a braking
// component (means -0.63 and -0.22), and 59 % of those above +0.5 m/s^2; the labels' means miss the recorded
// accelerations by 0.108 m/s^2 on average against 0.070 with the nearest mean. The nearest mean is monotone
// and keeps the sign wherever a component of that sign exists. AIDA (seed 0) trained on nearest-mean labels:
// offline MAE IQM (dense) 0.137 -> 0.109 m/s^2, online ADE IQM (dense, 3 episode seeds) 2.20/2.84/2.04 ->
// 1.26/1.69/1.41 m (README, "The action labels").
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace aida::models {

enum class ActionLabelRule { kMostProbable, kNearestMean };

struct GaussianMixture1d {
  Eigen::VectorXd weights, means, variances;  // per component, sorted by mean

  Eigen::Index num_components() const { return means.size(); }
  // log p(x) = log sum_k w_k N(x; mu_k, var_k)
  double LogDensity(double x) const;
  // argmax_k w_k N(x; mu_k, var_k)
  int MostProbableComponent(double x) const;
  // argmin_k |x - mu_k| (the first of equals)
  int NearestMeanComponent(double x) const;
  int Label(double x, ActionLabelRule rule) const {
    return rule == ActionLabelRule::kNearestMean ? NearestMeanComponent(x) : MostProbableComponent(x);
  }
};

struct GmmFit {
  GaussianMixture1d mixture;
  double log_likelihood = 0;  // sum over data
  double bic = 0;             // -2 logL + (3K - 1) log n
  int iterations = 0;
  bool converged = false;
};

struct GmmOptions {
  // EM runs on the data rounded to this grid, as weighted distinct values (0: exact values, weight 1 each).
  // A tenth of the smallest component sd below (0.01 m/s^2): the rounding adds at most quantum^2 / 12 to a
  // component's variance (Sheppard), < 0.1 % of the variance floor, and bounds EM's cost by the data's range
  // instead of its size (the default data: 141k steps, 873 distinct values).
  double quantum = 1e-3;
  int max_iterations = 300;
  double tolerance = 1e-7;       // relative change of the log-likelihood
  double min_variance = 1e-4;    // (0.01 m/s^2)^2: the label resolution; stops components collapsing on exact repeats
  // k-means++ initialisations; the best likelihood wins. Mixtures of 10-25 components on accelerations have
  // many local optima: with 3 restarts the BIC curve of the default data jumped by up to 300 between
  // neighbouring K (K = 8 chosen or not by the seed's luck); 20 make it smooth to about 50.
  int restarts = 20;
};

// EM for K components with seeded k-means++ initialisation. Requires data.size() >= K. The likelihood and BIC
// are those of the (rounded) data, n = data.size().
GmmFit FitGaussianMixture(const std::vector<double>& data, int num_components, std::uint64_t seed,
                          const GmmOptions& options = {});

struct BicSelection {
  std::vector<int> candidates;
  std::vector<double> bic;  // per candidate
  int best_index = 0;
  GmmFit best;
};

// Fits K = k_min..k_max (in parallel over the machine's cores; each K has its own seed, so the result does
// not depend on the number of threads) and returns the BIC curve and the minimum-BIC fit.
BicSelection SelectByBic(const std::vector<double>& data, int k_min, int k_max, std::uint64_t seed,
                         const GmmOptions& options = {});

}  // namespace aida::models
