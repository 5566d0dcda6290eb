// Summary statistics of the paper's evaluation protocol (Sec. V-C, DESIGN.md sec. 5).
#pragma once

#include <vector>

namespace aida::evaluation {

// Arithmetic mean; NaN for an empty input.
double Mean(const std::vector<double>& values);

// Median: the middle value of the sorted sample, the mean of the two middle values for even n (numpy's
// median). NaN for an empty input.
double Median(std::vector<double> values);

// Quantile q in [0, 1] by linear interpolation between order statistics: with x sorted, x[floor(h)] +
// (h - floor(h)) (x[floor(h) + 1] - x[floor(h)]), h = q (n - 1) (numpy's default). NaN for an empty input.
double Quantile(std::vector<double> values, double q);

// Sample standard deviation sqrt(sum (x - mean)^2 / (n - 1)); NaN for fewer than two values.
double StandardDeviation(const std::vector<double>& values);

// Interquartile mean: the mean of the middle 50%, equal to scipy.stats.trim_mean(x, 0.25): sort, cut
// floor(0.25 n) values from each end, average the rest. NaN for an empty input.
double InterquartileMean(std::vector<double> values);

struct WelchResult {
  double t = 0;                 // (mean_a - mean_b) / sqrt(var_a / n_a + var_b / n_b)
  double degrees_of_freedom = 0;  // Welch-Satterthwaite
  double p_two_sided = 1;       // 2 P(T_df > |t|), Student t distribution (Boost.Math)
};

// Two-sided Welch's t-test of two independent samples (unbiased variances). Needs at least two values in
// each sample; with zero variance in both, t is +-inf (p = 0) for different means and 0 (p = 1) for equal.
WelchResult WelchTTest(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace aida::evaluation
