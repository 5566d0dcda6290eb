#include "evaluation/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace aida::evaluation {
namespace {

TEST(InterquartileMean, EqualsScipyTrimMeanQuarterOnHandCases) {
  // trim_mean(x, 0.25) cuts floor(n / 4) values from each end of the sorted sample.
  EXPECT_DOUBLE_EQ(InterquartileMean({4, 1, 3, 2}), 2.5);              // n = 4: one from each end
  EXPECT_DOUBLE_EQ(InterquartileMean({5, 1, 4, 2, 3}), 3.0);           // n = 5: floor(1.25) = 1
  EXPECT_DOUBLE_EQ(InterquartileMean({3, 1, 2}), 2.0);                 // n < 4: nothing cut
  EXPECT_DOUBLE_EQ(InterquartileMean({7}), 7.0);
  EXPECT_DOUBLE_EQ(InterquartileMean({1, 1, 1, 5, 5, 5, 5, 9}), 4.0);  // ties straddling the cut: 1, 5, 5, 5 kept
  EXPECT_DOUBLE_EQ(InterquartileMean({100, -100, 0, 1, 2, 3, 4}), 2.0);  // outliers removed
  EXPECT_TRUE(std::isnan(InterquartileMean({})));
}

TEST(Median, IsTheMiddleValueOrTheMeanOfTheTwoMiddleValues) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(Median({5, 5, 1, 9}), 5.0);
  EXPECT_DOUBLE_EQ(Median({-7}), -7.0);
  EXPECT_TRUE(std::isnan(Median({})));
}

// numpy.quantile's default (linear): h = q (n - 1) between the order statistics; values from numpy 1.24.
TEST(Quantile, InterpolatesLinearlyBetweenOrderStatisticsAsNumpy) {
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 1.0), 4.0);
  EXPECT_NEAR(Quantile({10, -5, 7, 7, 0}, 0.9), 8.8, 1e-12);  // sorted -5 0 7 7 10, h = 3.6: 7 + 0.6 (10 - 7)
  EXPECT_NEAR(Quantile({10, -5, 7, 7, 0}, 0.001), -4.98, 1e-12);
  EXPECT_DOUBLE_EQ(Quantile({3}, 0.7), 3.0);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

// Two-sided p of Student's t by direct numerical integration of the density, independent of Boost:
// p = 2 int_|t|^inf f(x) dx with x = |t| + u / (1 - u), Simpson's rule on u in [0, 1).
double StudentTwoSidedP(double t, double df) {
  const double log_c = std::lgamma((df + 1) / 2) - std::lgamma(df / 2) - 0.5 * std::log(df * M_PI);
  const auto density = [&](double x) { return std::exp(log_c - (df + 1) / 2 * std::log1p(x * x / df)); };
  const int n = 200000;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double u = std::min(static_cast<double>(i) / n, 1 - 1e-12);
    const double x = std::abs(t) + u / (1 - u), dx_du = 1 / ((1 - u) * (1 - u));
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    sum += w * density(x) * dx_du;
  }
  return 2 * sum / (3.0 * n);
}

TEST(WelchTTest, MatchesTheTextbookExampleAndAnIndependentIntegration) {
  // Welch (1947)-style example with unequal variances (as in the Wikipedia article on Welch's t-test):
  // t = -2.46, df = 24.99, p = 0.021.
  const std::vector<double> a = {27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1, 21.9, 22.6, 23.1, 19.6, 19.0, 21.7, 21.4};
  const std::vector<double> b = {27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0, 24.8, 20.2, 21.9, 22.1, 22.9, 20.5, 24.4};
  const WelchResult r = WelchTTest(a, b);
  EXPECT_NEAR(r.t, -2.46, 0.005);
  EXPECT_NEAR(r.degrees_of_freedom, 24.99, 0.005);
  EXPECT_NEAR(r.p_two_sided, 0.021, 0.0005);
  EXPECT_NEAR(r.p_two_sided, StudentTwoSidedP(r.t, r.degrees_of_freedom), 1e-7);
}

TEST(WelchTTest, EqualVariancesAndSizesGivePooledDegreesOfFreedom) {
  // With equal sample variances and sizes, df = 2 (n - 1) and t is the pooled two-sample t.
  const std::vector<double> a = {1, 2, 3, 4, 5}, b = {3, 4, 5, 6, 7};
  const WelchResult r = WelchTTest(a, b);
  EXPECT_NEAR(r.degrees_of_freedom, 8.0, 1e-12);
  EXPECT_NEAR(r.t, -2.0 / std::sqrt(2.5 / 5 + 2.5 / 5), 1e-12);
  EXPECT_NEAR(r.p_two_sided, StudentTwoSidedP(r.t, 8.0), 1e-7);
  EXPECT_NEAR(WelchTTest(b, a).t, -r.t, 1e-12);
}

TEST(WelchTTest, ConstantSamples) {
  EXPECT_EQ(WelchTTest({2, 2, 2}, {2, 2}).p_two_sided, 1.0);
  EXPECT_EQ(WelchTTest({2, 2, 2}, {3, 3}).p_two_sided, 0.0);
}

}  // namespace
}  // namespace aida::evaluation

namespace aida::evaluation {
namespace {

// numpy.std([2, 4, 4, 4, 5, 5, 7, 9], ddof=1) = sqrt(32 / 7).
TEST(StandardDeviation, UnbiasedSampleStandardDeviation) {
  EXPECT_NEAR(StandardDeviation({2, 4, 4, 4, 5, 5, 7, 9}), std::sqrt(32.0 / 7.0), 1e-15);
  EXPECT_DOUBLE_EQ(StandardDeviation({3, 3}), 0.0);
  EXPECT_TRUE(std::isnan(StandardDeviation({1.0})));
}

}  // namespace
}  // namespace aida::evaluation
