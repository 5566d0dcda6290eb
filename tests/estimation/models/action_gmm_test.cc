#include "models/action_gmm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace aida::models {
namespace {

// Samples of 0.3 N(-1.5, 0.2^2) + 0.5 N(0, 0.1^2) + 0.2 N(1, 0.3^2).
std::vector<double> ThreeComponents(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit;
  std::vector<double> x;
  for (int i = 0; i < n; ++i) {
    const double u = unit(rng);
    x.push_back(u < 0.3 ? -1.5 + 0.2 * normal(rng) : u < 0.8 ? 0.1 * normal(rng) : 1.0 + 0.3 * normal(rng));
  }
  return x;
}

TEST(GaussianMixture, EmRecoversKnownComponents) {
  const GmmFit fit = FitGaussianMixture(ThreeComponents(20000, 1), 3, 7);
  ASSERT_EQ(fit.mixture.num_components(), 3);
  // Tolerances: a few standard errors of each estimate with 20000 samples.
  EXPECT_NEAR(fit.mixture.means[0], -1.5, 0.02);
  EXPECT_NEAR(fit.mixture.means[1], 0.0, 0.01);
  EXPECT_NEAR(fit.mixture.means[2], 1.0, 0.03);
  EXPECT_NEAR(fit.mixture.weights[0], 0.3, 0.02);
  EXPECT_NEAR(fit.mixture.weights[1], 0.5, 0.02);
  EXPECT_NEAR(std::sqrt(fit.mixture.variances[0]), 0.2, 0.01);
  EXPECT_NEAR(std::sqrt(fit.mixture.variances[2]), 0.3, 0.02);
  EXPECT_TRUE(fit.converged);
}

TEST(GaussianMixture, BicSelectsTheTrueNumberOfComponents) {
  const BicSelection s = SelectByBic(ThreeComponents(5000, 2), 1, 6, 3);
  EXPECT_EQ(s.candidates[s.best_index], 3);
  ASSERT_EQ(s.bic.size(), 6u);
  EXPECT_GT(s.bic[0], s.bic[2]);  // one Gaussian is clearly worse
}

// Samples of ThreeComponents on a 0.005 grid, as the recorded accelerations are (speeds with 3 decimals,
// differenced over 0.2 s): many exact repeats, which EM sees as weighted distinct values.
std::vector<double> OnGrid(std::vector<double> x) {
  for (double& v : x) v = 0.005 * std::round(v / 0.005);
  return x;
}

TEST(GaussianMixture, TheWeightedFitIsAStationaryPointOfEmOnTheRawPoints) {
  // Oracle: one brute-force EM step over every raw point (no weights, no compression) from the fitted mixture
  // reproduces it, and the fitted log-likelihood is the raw points' sum of log p(x).
  const std::vector<double> data = OnGrid(ThreeComponents(20000, 5));
  GmmOptions o;
  o.tolerance = 1e-12;
  o.max_iterations = 2000;
  const GmmFit fit = FitGaussianMixture(data, 3, 9, o);
  ASSERT_TRUE(fit.converged);
  const GaussianMixture1d& m = fit.mixture;
  double log_likelihood = 0;
  Eigen::Vector3d nk = Eigen::Vector3d::Zero(), sum_x = nk, sum_xx = nk;
  for (double x : data) {
    const double log_p = m.LogDensity(x);
    log_likelihood += log_p;
    for (int c = 0; c < 3; ++c) {
      const double r = std::exp(std::log(m.weights[c]) - 0.5 * std::log(2 * M_PI * m.variances[c]) -
                                0.5 * (x - m.means[c]) * (x - m.means[c]) / m.variances[c] - log_p);
      nk[c] += r;
      sum_x[c] += r * x;
      sum_xx[c] += r * x * x;
    }
  }
  EXPECT_NEAR(fit.log_likelihood, log_likelihood, 1e-9 * std::abs(log_likelihood));
  for (int c = 0; c < 3; ++c) {
    const double mean = sum_x[c] / nk[c];
    EXPECT_NEAR(m.weights[c], nk[c] / data.size(), 1e-6);
    EXPECT_NEAR(m.means[c], mean, 1e-5);
    EXPECT_NEAR(m.variances[c], sum_xx[c] / nk[c] - mean * mean, 1e-5);
  }
}

TEST(GaussianMixture, RoundingToTheQuantumChangesTheFitByFarLessThanItsStandardErrors) {
  // Continuous data: the default quantum (1e-3) against exact values; standard errors here are ~1e-3.
  const std::vector<double> data = ThreeComponents(20000, 6);
  GmmOptions exact;
  exact.quantum = 0;
  const GmmFit a = FitGaussianMixture(data, 3, 2), b = FitGaussianMixture(data, 3, 2, exact);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(a.mixture.means[c], b.mixture.means[c], 1e-4);
    EXPECT_NEAR(a.mixture.weights[c], b.mixture.weights[c], 1e-4);
    EXPECT_NEAR(std::sqrt(a.mixture.variances[c]), std::sqrt(b.mixture.variances[c]), 1e-4);
  }
  EXPECT_NEAR(a.log_likelihood, b.log_likelihood, 1e-4 * std::abs(b.log_likelihood));
}

TEST(GaussianMixture, SameSeedSameFit) {
  const auto data = ThreeComponents(3000, 4);
  const GmmFit a = FitGaussianMixture(data, 4, 11), b = FitGaussianMixture(data, 4, 11);
  EXPECT_EQ(a.mixture.means, b.mixture.means);
  EXPECT_EQ(a.mixture.variances, b.mixture.variances);
}

TEST(GaussianMixture, MostProbableComponentAndDensity) {
  GaussianMixture1d m;
  m.weights = Eigen::Vector2d(0.5, 0.5);
  m.means = Eigen::Vector2d(-1, 1);
  m.variances = Eigen::Vector2d(0.25, 0.25);
  EXPECT_EQ(m.MostProbableComponent(-0.8), 0);
  EXPECT_EQ(m.MostProbableComponent(0.3), 1);
  // At x = 1: 0.5 N(1;1,.25) + 0.5 N(1;-1,.25).
  const double pdf = 0.5 / std::sqrt(2 * M_PI * 0.25) * (1 + std::exp(-4.0 / 0.5));
  EXPECT_NEAR(m.LogDensity(1.0), std::log(pdf), 1e-12);
}

// A narrow component beside a wide one of the other sign (the default data's +0.31 m/s^2 sd 0.12 beside
// -0.22 sd 0.43): far in the narrow one's tail the wide one is the more probable, so the most probable label
// of a strong acceleration brakes. The nearest mean is monotone and keeps the sign.
TEST(GaussianMixture, TheNearestMeanLabelIsMonotoneWhereTheMostProbableOneFlipsSign) {
  GaussianMixture1d m;
  m.weights = Eigen::Vector2d(0.6, 0.4);
  m.means = Eigen::Vector2d(-0.22, 0.31);
  m.variances = Eigen::Vector2d(0.43 * 0.43, 0.12 * 0.12);
  EXPECT_EQ(m.MostProbableComponent(0.35), 1);
  EXPECT_EQ(m.MostProbableComponent(1.0), 0);  // +1 m/s^2 labelled with the braking component
  EXPECT_EQ(m.Label(1.0, ActionLabelRule::kMostProbable), 0);
  EXPECT_EQ(m.Label(1.0, ActionLabelRule::kNearestMean), 1);
  int previous = 0;
  for (double x = -3; x <= 3; x += 0.01) {
    const int label = m.NearestMeanComponent(x);
    EXPECT_GE(label, previous) << x;
    EXPECT_EQ(label, x > 0.045 ? 1 : 0) << x;  // the midpoint of the means
    previous = label;
  }
}

}  // namespace
}  // namespace aida::models
