#include "preprocess/trajectory_smoothing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"

namespace aida::preprocess {
namespace {

std::vector<double> Polynomial(int n, const std::vector<double>& coefficients) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) {
    double v = 0, power = 1;
    for (double c : coefficients) {
      v += c * power;
      power *= 0.1 * i;
    }
    x[i] = v;
  }
  return x;
}

TEST(SmoothSema, KeepsALinearTrendExactlyIncludingTheEnds) {
  // The window is symmetric everywhere (it shrinks at the ends), so a constant-speed track is unchanged.
  const std::vector<double> x = Polynomial(80, {3.0, 12.5});
  const std::vector<double> y = SmoothSema(x, 0.5, 0.1);
  for (int i = 0; i < 80; ++i) EXPECT_NEAR(y[i], x[i], 1e-9) << i;
}

TEST(SmoothSema, ReducesWhiteNoiseByTheKernelsVarianceFactor) {
  // For interior samples, var(x~) / var(x) = sum w_k^2 / (sum w_k)^2, w_k = exp(-|k| / Delta), |k| <= 3 Delta.
  const double width_s = 0.5, dt_s = 0.1, delta = width_s / dt_s;
  double sum = 0, sum_sq = 0;
  for (int k = -15; k <= 15; ++k) {
    const double w = std::exp(-std::abs(k) / delta);
    sum += w;
    sum_sq += w * w;
  }
  const double expected = sum_sq / (sum * sum);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> x(200000);
  for (double& v : x) v = normal(rng);
  const std::vector<double> y = SmoothSema(x, width_s, dt_s);
  double var = 0;
  for (std::size_t i = 15; i + 15 < y.size(); ++i) var += y[i] * y[i];
  var /= static_cast<double>(y.size() - 30);
  // 200k samples, correlated over ~30: the relative standard error of the variance is about 2 %.
  EXPECT_NEAR(var / expected, 1.0, 0.06);
}

TEST(SmoothSavitzkyGolay, IsExactForPolynomialsUpToItsDegree) {
  const std::vector<double> cubic = Polynomial(60, {1.0, -2.0, 0.7, 0.15});
  const std::vector<double> y = SmoothSavitzkyGolay(cubic, 11, 3);
  for (int i = 0; i < 60; ++i) EXPECT_NEAR(y[i], cubic[i], 1e-8) << i;
  // Degree 1 does not keep a parabola's curvature in the interior: centre value biased by c2 (dt)^2 m(m+1)/3.
  const std::vector<double> parabola = Polynomial(60, {0.0, 0.0, 1.0});
  const std::vector<double> z = SmoothSavitzkyGolay(parabola, 11, 1);
  EXPECT_NEAR(z[30] - parabola[30], 0.01 * 5 * 6 / 3.0, 1e-9);
}

TEST(SmoothTracks, VelocitiesBecomeTheSmoothedPositionsDifferences) {
  interaction::TrackFile f;
  const int n = 50;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 0.2);
  for (int i = 0; i < n; ++i) {
    f.table.x_m.push_back(10.0 * 0.1 * i + noise(rng));
    f.table.y_m.push_back(2.0 + noise(rng));
    f.table.vx_mps.push_back(10.0);
    f.table.vy_mps.push_back(0.0);
  }
  f.segments.push_back({1, 0, 0, n});
  const std::vector<double> raw_x = f.table.x_m;
  SmoothTracks(f, ParseSmoothingSpec("sema:0.5", "--smooth"));
  for (int i = 1; i + 1 < n; ++i) EXPECT_NEAR(f.table.vx_mps[i], (f.table.x_m[i + 1] - f.table.x_m[i - 1]) / 0.2, 1e-9);
  EXPECT_NEAR(f.table.vx_mps[0], (f.table.x_m[1] - f.table.x_m[0]) / 0.1, 1e-9);
  // The smoothed positions are closer to the truth than the raw ones (noise sd 0.2 m).
  double raw_error = 0, smooth_error = 0;
  for (int i = 0; i < n; ++i) {
    raw_error += std::pow(raw_x[i] - 1.0 * i, 2);
    smooth_error += std::pow(f.table.x_m[i] - 1.0 * i, 2);
  }
  EXPECT_LT(smooth_error, 0.5 * raw_error);
}

TEST(ParseSmoothingSpec, AcceptsTheThreeFormsAndNamesTheFieldOtherwise) {
  EXPECT_EQ(ParseSmoothingSpec("none", "--smooth").kind, SmoothingSpec::Kind::kNone);
  const SmoothingSpec s = ParseSmoothingSpec("sema:0.5", "--smooth");
  EXPECT_EQ(s.kind, SmoothingSpec::Kind::kSema);
  EXPECT_DOUBLE_EQ(s.sema_width_s, 0.5);
  EXPECT_EQ(s.Text(), "sema:0.5");
  const SmoothingSpec g = ParseSmoothingSpec("savgol:21,3", "--smooth");
  EXPECT_EQ(g.savgol_window, 21);
  EXPECT_EQ(g.savgol_order, 3);
  EXPECT_EQ(g.Text(), "savgol:21,3");
  for (const char* bad : {"", "sema", "sema:", "sema:-1", "sema:nan", "sema:0.5x", "savgol:20,3", "savgol:21", "savgol:21,21", "savgol:1,0",
                          "savgol:2.5,1", "gauss:1"}) {
    try {
      ParseSmoothingSpec(bad, "--smooth");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--smooth"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace aida::preprocess
