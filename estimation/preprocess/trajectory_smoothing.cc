#include "preprocess/trajectory_smoothing.h"

#include <fmt/core.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>

#include "core/error.h"
#include "core/finite_difference.h"
#include "core/number_text.h"
#include "features/car_following_features.h"

namespace aida::preprocess {
namespace {

using features::kStep_s;

bool ParseNumber(const std::string& text, double& value) {
  const std::optional<double> v = ParseFiniteNumber(text);
  if (v) value = *v;
  return v.has_value();
}

// Savitzky-Golay weights of the centre sample for a half-width m and degree p (p <= 2m): the first row of the
// least-squares pseudo-inverse (A^T A)^{-1} A^T with A_{k,j} = k^j, k = -m..m.
Eigen::VectorXd SavitzkyGolayWeights(int m, int p) {
  Eigen::MatrixXd a(2 * m + 1, p + 1);
  for (int k = -m; k <= m; ++k) {
    for (int j = 0; j <= p; ++j) a(k + m, j) = std::pow(static_cast<double>(k), j);
  }
  const Eigen::MatrixXd pinv = (a.transpose() * a).ldlt().solve(a.transpose());
  return pinv.row(0).transpose();
}

// Value at the fraction q of the sorted values (nearest rank).
double Quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

std::string SmoothingSpec::Text() const {
  switch (kind) {
    case Kind::kNone: return "none";
    case Kind::kSema: return fmt::format("sema:{}", sema_width_s);
    case Kind::kSavitzkyGolay: return fmt::format("savgol:{},{}", savgol_window, savgol_order);
  }
  return "none";
}

SmoothingSpec ParseSmoothingSpec(const std::string& text, const std::string& field) {
  SmoothingSpec s;
  if (text == "none") return s;
  const auto bad = [&](const std::string& why) { return InputError({field, 0, text}, why + " (expected none, sema:T or savgol:W,P)"); };
  if (text.rfind("sema:", 0) == 0) {
    s.kind = SmoothingSpec::Kind::kSema;
    if (!ParseNumber(text.substr(5), s.sema_width_s) || s.sema_width_s <= 0 || s.sema_width_s > 10) {
      throw bad("the sEMA width T must be a number of seconds in (0, 10]");
    }
    return s;
  }
  if (text.rfind("savgol:", 0) == 0) {
    s.kind = SmoothingSpec::Kind::kSavitzkyGolay;
    const std::string args = text.substr(7);
    const std::size_t comma = args.find(',');
    double w = 0, p = 0;
    if (comma == std::string::npos || !ParseNumber(args.substr(0, comma), w) || !ParseNumber(args.substr(comma + 1), p) ||
        w != std::floor(w) || p != std::floor(p)) {
      throw bad("Savitzky-Golay needs an integer window and degree");
    }
    s.savgol_window = static_cast<int>(w);
    s.savgol_order = static_cast<int>(p);
    if (s.savgol_window < 3 || s.savgol_window > 201 || s.savgol_window % 2 == 0) throw bad("the window must be odd, 3..201");
    if (s.savgol_order < 0 || s.savgol_order >= s.savgol_window) throw bad("the degree must be in 0..window-1");
    return s;
  }
  throw bad("unknown smoother");
}

std::vector<double> SmoothSema(const std::vector<double>& x, double width_s, double dt_s) {
  const int n = static_cast<int>(x.size());
  const double delta = width_s / dt_s;  // kernel width in samples
  const int reach = static_cast<int>(std::ceil(3 * delta));
  std::vector<double> kernel(reach + 1);
  for (int k = 0; k <= reach; ++k) kernel[k] = std::exp(-k / delta);
  std::vector<double> y(n);
  for (int i = 0; i < n; ++i) {
    const int d = std::min({reach, i, n - 1 - i});
    double sum = kernel[0] * x[i], weight = kernel[0];
    for (int k = 1; k <= d; ++k) {
      sum += kernel[k] * (x[i - k] + x[i + k]);
      weight += 2 * kernel[k];
    }
    y[i] = sum / weight;
  }
  return y;
}

std::vector<double> SmoothSavitzkyGolay(const std::vector<double>& x, int window, int order) {
  const int n = static_cast<int>(x.size());
  const int half = window / 2;
  std::vector<Eigen::VectorXd> weights(half + 1);  // by half-width actually used
  for (int m = 0; m <= half; ++m) weights[m] = SavitzkyGolayWeights(m, std::min(order, 2 * m));
  std::vector<double> y(n);
  for (int i = 0; i < n; ++i) {
    const int m = std::min({half, i, n - 1 - i});
    double sum = 0;
    for (int k = -m; k <= m; ++k) sum += weights[m][k + m] * x[i + k];
    y[i] = sum;
  }
  return y;
}

void SmoothTracks(interaction::TrackFile& file, const SmoothingSpec& spec) {
  if (spec.kind == SmoothingSpec::Kind::kNone) return;
  interaction::TrackTable& t = file.table;
  std::vector<double> x, y, vx, vy;
  for (const interaction::TrackSegment& seg : file.segments) {
    x.assign(t.x_m.begin() + seg.begin_row, t.x_m.begin() + seg.end_row);
    y.assign(t.y_m.begin() + seg.begin_row, t.y_m.begin() + seg.end_row);
    if (spec.kind == SmoothingSpec::Kind::kSema) {
      x = SmoothSema(x, spec.sema_width_s, kStep_s);
      y = SmoothSema(y, spec.sema_width_s, kStep_s);
    } else {
      x = SmoothSavitzkyGolay(x, spec.savgol_window, spec.savgol_order);
      y = SmoothSavitzkyGolay(y, spec.savgol_window, spec.savgol_order);
    }
    CentralDifference(x, kStep_s, vx);
    CentralDifference(y, kStep_s, vy);
    std::copy(x.begin(), x.end(), t.x_m.begin() + seg.begin_row);
    std::copy(y.begin(), y.end(), t.y_m.begin() + seg.begin_row);
    if (seg.num_frames() >= 2) {
      std::copy(vx.begin(), vx.end(), t.vx_mps.begin() + seg.begin_row);
      std::copy(vy.begin(), vy.end(), t.vy_mps.begin() + seg.begin_row);
    }
  }
}

nlohmann::json KinematicsSummary(const std::vector<const interaction::TrackFile*>& files) {
  std::vector<double> speed, accel, abs_jerk;
  long steps = 0, hard = 0;
  for (const interaction::TrackFile* f : files) {
    const interaction::TrackTable& t = f->table;
    for (const interaction::TrackSegment& seg : f->segments) {
      speed.clear();
      for (int r = seg.begin_row; r < seg.end_row; ++r) speed.push_back(std::hypot(t.vx_mps[r], t.vy_mps[r]));
      CentralDifference(speed, kStep_s, accel);
      for (std::size_t i = 0; i < accel.size(); ++i) {
        ++steps;
        hard += std::abs(accel[i]) > 3.0;
        if (i > 0) abs_jerk.push_back(std::abs(accel[i] - accel[i - 1]) / kStep_s);
      }
    }
  }
  const double share = steps > 0 ? static_cast<double>(hard) / static_cast<double>(steps) : 0.0;
  return {{"steps", steps},
          {"share_abs_accel_above_3_mps2", share},
          {"abs_jerk_mps3", {{"p50", Quantile(abs_jerk, 0.5)}, {"p90", Quantile(abs_jerk, 0.9)}, {"p99", Quantile(abs_jerk, 0.99)}}}};
}

}  // namespace aida::preprocess
