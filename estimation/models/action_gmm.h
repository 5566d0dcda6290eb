// Action discretisation (paper Sec. V-B, DESIGN.md sec. 4): a 1-D Gaussian mixture on training
// accelerations fitted by EM, the number of components chosen by BIC. A step's discrete action is its most
// probable component; a discrete action maps back to its component mean.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace aida::models {

struct GaussianMixture1d {
  Eigen::VectorXd weights, means, variances;  // per component, sorted by mean

  Eigen::Index num_components() const { return means.size(); }
  // log p(x) = log sum_k w_k N(x; mu_k, var_k)
  double LogDensity(double x) const;
  // argmax_k w_k N(x; mu_k, var_k)
  int MostProbableComponent(double x) const;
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
