#include "geometry/frenet_path.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aida::geometry {
namespace {

constexpr double kMergeDistance_m = 1e-3;
// Long chords are subdivided before the spline is fitted: a natural spline through unevenly spaced knots
// overshoots on long straight pieces next to curves; with knots at most 2 m apart the overshoot decays
// within a few knots of a corner.
constexpr double kMaxKnotSpacing_m = 2.0;
// The longest straight piece of a lane centreline accepted (100 km): longer means a node far off the map.
constexpr double kMaxSegment_m = 1e5;
constexpr double kSampleSpacing_m = 0.5;
constexpr double kCellSize_m = 2.0;
// 1 - kappa d is clamped here: a point at or beyond the centre of curvature has no unique projection.
constexpr double kMinMetricFactor = 1e-3;

// 8-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr double kGlNodes[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                0.7966664774136267,  0.9602898564975363};
constexpr double kGlWeights[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                  0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                  0.2223810344533745, 0.1012285362903763};

inline double Cross(const Point& a, const Point& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

double WrapAngle(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * M_PI);
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

FrenetPath::FrenetPath(const std::vector<Point>& centreline) {
  for (const Point& p : centreline) {
    if (!p.allFinite()) throw std::invalid_argument("a reference path point is not finite");
    if (!knots_.empty() && (p - knots_.back()).norm() < kMergeDistance_m) continue;
    // A lane longer than this is not a road map (a mis-projected node): refused before resampling it.
    if (!knots_.empty() && (p - knots_.back()).norm() > kMaxSegment_m) {
      throw std::invalid_argument("a reference path segment is longer than 100 km (a node far off the map?)");
    }
    if (!knots_.empty()) {
      const Point from = knots_.back();
      const int pieces = static_cast<int>(std::ceil((p - from).norm() / kMaxKnotSpacing_m));
      for (int k = 1; k < pieces; ++k) knots_.push_back(from + (p - from) * (static_cast<double>(k) / pieces));
    }
    knots_.push_back(p);
  }
  if (knots_.size() < 2) throw std::invalid_argument("a reference path needs at least two distinct points");
  const int n = static_cast<int>(knots_.size());
  knot_u_.assign(n, 0.0);
  for (int i = 1; i < n; ++i) knot_u_[i] = knot_u_[i - 1] + (knots_[i] - knots_[i - 1]).norm();

  // Natural cubic spline: solve the tridiagonal system for the second derivatives M_i (M_0 = M_{n-1} = 0).
  std::vector<Point> second(n, Point::Zero());
  if (n > 2) {
    std::vector<double> diag(n), upper(n);
    std::vector<Point> rhs(n, Point::Zero());
    for (int i = 1; i < n - 1; ++i) {
      const double h0 = knot_u_[i] - knot_u_[i - 1], h1 = knot_u_[i + 1] - knot_u_[i];
      diag[i] = 2.0 * (h0 + h1);
      upper[i] = h1;
      rhs[i] = 6.0 * ((knots_[i + 1] - knots_[i]) / h1 - (knots_[i] - knots_[i - 1]) / h0);
    }
    // Thomas algorithm on rows 1..n-2 (lower coefficient of row i is h_{i-1} = knot_u_[i]-knot_u_[i-1]).
    for (int i = 2; i < n - 1; ++i) {
      const double lower = knot_u_[i] - knot_u_[i - 1];
      const double m = lower / diag[i - 1];
      diag[i] -= m * upper[i - 1];
      rhs[i] -= m * rhs[i - 1];
    }
    for (int i = n - 2; i >= 1; --i) {
      second[i] = (rhs[i] - (i + 1 < n - 1 ? upper[i] * second[i + 1] : Point::Zero().eval())) / diag[i];
    }
  }
  coef_b_.resize(n - 1);
  coef_c_.resize(n - 1);
  coef_d_.resize(n - 1);
  for (int k = 0; k < n - 1; ++k) {
    const double h = knot_u_[k + 1] - knot_u_[k];
    coef_b_[k] = (knots_[k + 1] - knots_[k]) / h - h * (2.0 * second[k] + second[k + 1]) / 6.0;
    coef_c_[k] = second[k] / 2.0;
    coef_d_[k] = (second[k + 1] - second[k]) / (6.0 * h);
  }
  start_tangent_ = coef_b_.front().normalized();
  end_tangent_ = EvaluateU(knot_u_.back()).dp.normalized();

  knot_s_.assign(n, 0.0);
  for (int k = 0; k < n - 1; ++k) {
    const double h = knot_u_[k + 1] - knot_u_[k];
    double segment = 0.0;
    for (int g = 0; g < 8; ++g) segment += kGlWeights[g] * SegmentVelocity(k, 0.5 * h * (kGlNodes[g] + 1)).norm();
    knot_s_[k + 1] = knot_s_[k] + 0.5 * h * segment;
  }

  // Samples and their grid.
  const double total_u = knot_u_.back();
  const int num_samples = std::max(2, static_cast<int>(std::ceil(total_u / kSampleSpacing_m)) + 1);
  Aabb box;
  for (int i = 0; i < num_samples; ++i) {
    const double u = total_u * i / (num_samples - 1);
    sample_u_.push_back(u);
    sample_xy_.push_back(EvaluateU(u).p);
    box.Extend(sample_xy_.back());
  }
  grid_origin_ = box.min;
  grid_nx_ = static_cast<int>((box.max.x() - box.min.x()) / kCellSize_m) + 1;
  grid_ny_ = static_cast<int>((box.max.y() - box.min.y()) / kCellSize_m) + 1;
  std::vector<int> cell_of(num_samples);
  cell_begin_.assign(grid_nx_ * grid_ny_ + 1, 0);
  for (int i = 0; i < num_samples; ++i) {
    const int cx = std::min(grid_nx_ - 1, static_cast<int>((sample_xy_[i].x() - grid_origin_.x()) / kCellSize_m));
    const int cy = std::min(grid_ny_ - 1, static_cast<int>((sample_xy_[i].y() - grid_origin_.y()) / kCellSize_m));
    cell_of[i] = cy * grid_nx_ + cx;
    ++cell_begin_[cell_of[i] + 1];
  }
  for (std::size_t c = 1; c < cell_begin_.size(); ++c) cell_begin_[c] += cell_begin_[c - 1];
  cell_samples_.resize(num_samples);
  std::vector<int> fill(cell_begin_.begin(), cell_begin_.end() - 1);
  for (int i = 0; i < num_samples; ++i) cell_samples_[fill[cell_of[i]]++] = i;
}

int FrenetPath::SegmentOfU(double u, int hint) const {
  const int last = static_cast<int>(knot_u_.size()) - 2;
  // Newton steps and quadrature nodes stay within a segment or two of the hint: walk before searching.
  if (hint >= 0 && hint <= last) {
    for (int step = 0; step < 3; ++step) {
      if (u < knot_u_[hint] && hint > 0) {
        --hint;
      } else if (u >= knot_u_[hint + 1] && hint < last) {
        ++hint;
      } else {
        return hint;
      }
    }
  }
  const auto it = std::upper_bound(knot_u_.begin(), knot_u_.end(), u);
  return std::clamp(static_cast<int>(it - knot_u_.begin()) - 1, 0, last);
}

Point FrenetPath::SegmentVelocity(int k, double t) const {
  return coef_b_[k] + t * (2.0 * coef_c_[k] + 3.0 * t * coef_d_[k]);
}

FrenetPath::Derivatives FrenetPath::EvaluateU(double u, int* segment_hint) const {
  if (u < 0.0) return {knots_.front() + u * start_tangent_, start_tangent_, Point::Zero()};
  const double total_u = knot_u_.back();
  if (u > total_u) {
    // Position and tangent at the end come from the last segment (not from end_tangent_ recursion).
    const int k = static_cast<int>(knot_u_.size()) - 2;
    const double t = total_u - knot_u_[k];
    const Point end = knots_[k] + t * (coef_b_[k] + t * (coef_c_[k] + t * coef_d_[k]));
    return {end + (u - total_u) * end_tangent_, end_tangent_, Point::Zero()};
  }
  const int k = SegmentOfU(u, segment_hint ? *segment_hint : -1);
  if (segment_hint) *segment_hint = k;
  const double t = u - knot_u_[k];
  return {knots_[k] + t * (coef_b_[k] + t * (coef_c_[k] + t * coef_d_[k])), SegmentVelocity(k, t),
          2.0 * coef_c_[k] + 6.0 * t * coef_d_[k]};
}

double FrenetPath::ArcLengthAtU(double u, int segment_hint) const {
  if (u <= 0.0) return u;  // unit-speed extension before the start
  const double total_u = knot_u_.back();
  if (u >= total_u) return knot_s_.back() + (u - total_u);
  const int k = SegmentOfU(u, segment_hint);
  const double h = u - knot_u_[k];
  double partial = 0.0;
  for (int g = 0; g < 8; ++g) partial += kGlWeights[g] * SegmentVelocity(k, 0.5 * h * (kGlNodes[g] + 1)).norm();
  return knot_s_[k] + 0.5 * h * partial;
}

double FrenetPath::UAtArcLength(double s_m) const {
  if (s_m <= 0.0) return s_m;
  if (s_m >= knot_s_.back()) return knot_u_.back() + (s_m - knot_s_.back());
  const auto it = std::upper_bound(knot_s_.begin(), knot_s_.end(), s_m);
  const int k = std::clamp(static_cast<int>(it - knot_s_.begin()) - 1, 0, static_cast<int>(knot_s_.size()) - 2);
  const double h = knot_u_[k + 1] - knot_u_[k];
  double u = knot_u_[k] + h * (s_m - knot_s_[k]) / (knot_s_[k + 1] - knot_s_[k]);
  for (int iter = 0; iter < 8; ++iter) {
    const double step = (ArcLengthAtU(u, k) - s_m) / SegmentVelocity(k, u - knot_u_[k]).norm();
    u = std::clamp(u - step, knot_u_[k], knot_u_[k + 1]);
    if (std::abs(step) < 1e-12) break;
  }
  return u;
}

PathPoint FrenetPath::MakePathPoint(double u, const Derivatives& der, int segment_hint) const {
  const double speed = der.dp.norm();
  return {ArcLengthAtU(u, segment_hint), der.p, std::atan2(der.dp.y(), der.dp.x()), Cross(der.dp, der.ddp) / (speed * speed * speed)};
}

PathPoint FrenetPath::Evaluate(double s_m) const {
  const double u = UAtArcLength(s_m);
  PathPoint point = MakePathPoint(u, EvaluateU(u));
  point.s_m = s_m;  // exact by construction; avoids re-integrating
  return point;
}

double FrenetPath::NearestSampleU(const Point& xy) const {
  // Ring search around the cell of the point clamped into the grid. Projection onto the grid box is
  // non-expansive, so every sample in a ring beyond r lies at least r * cell from the query point.
  const Point local = xy - grid_origin_;
  const int cx = std::clamp(static_cast<int>(std::floor(local.x() / kCellSize_m)), 0, grid_nx_ - 1);
  const int cy = std::clamp(static_cast<int>(std::floor(local.y() / kCellSize_m)), 0, grid_ny_ - 1);
  double best_sq = 1e300;
  int best = 0;
  const int max_ring = std::max(grid_nx_, grid_ny_);
  for (int r = 0; r <= max_ring; ++r) {
    for (int y = cy - r; y <= cy + r; ++y) {
      if (y < 0 || y >= grid_ny_) continue;
      const bool edge_row = (y == cy - r || y == cy + r);
      for (int x = cx - r; x <= cx + r; x += (edge_row ? 1 : 2 * r)) {
        if (x >= 0 && x < grid_nx_) {
          const int cell = y * grid_nx_ + x;
          for (int i = cell_begin_[cell]; i < cell_begin_[cell + 1]; ++i) {
            const double dist_sq = (sample_xy_[cell_samples_[i]] - xy).squaredNorm();
            if (dist_sq < best_sq) {
              best_sq = dist_sq;
              best = cell_samples_[i];
            }
          }
        }
        if (r == 0) break;
      }
    }
    const double bound = r * kCellSize_m;
    if (best_sq <= bound * bound) break;
  }
  return sample_u_[best];
}

Projection FrenetPath::Project(const Point& xy) const {
  // Newton's method on g(u) = (P(u) - q) . P'(u) = 0 from the nearest sample, with a bracket of one
  // sample spacing on either side and bisection whenever Newton would leave it or g' <= 0.
  const double u0 = NearestSampleU(xy);
  const double total_u = knot_u_.back();
  double lo = u0 - kSampleSpacing_m, hi = u0 + kSampleSpacing_m;
  if (u0 <= 0.0) lo = -1e9;          // the start extension is unbounded
  if (u0 >= total_u) hi = 1e9;       // so is the end extension
  int segment = -1;
  auto g = [&](double u, Derivatives* der) {
    *der = EvaluateU(u, &segment);
    return (der->p - xy).dot(der->dp);
  };
  Derivatives der;
  // Establish a sign-change bracket (g < 0 below the foot, > 0 above it), widening it step by step when
  // the nearest sample's neighbours do not enclose the foot (tight curves); beyond the path's ends the
  // linear extensions guarantee a sign change.
  for (double widen = kSampleSpacing_m; g(lo, &der) > 0 && lo > -1e9; widen *= 2) lo = (lo <= 0.0) ? -1e9 : lo - widen;
  for (double widen = kSampleSpacing_m; g(hi, &der) < 0 && hi < 1e9; widen *= 2) hi = (hi >= total_u) ? 1e9 : hi + widen;
  double u = u0;
  double gu = g(u, &der);
  for (int iter = 0; iter < 50 && gu != 0.0; ++iter) {
    if (gu < 0) {
      lo = u;
    } else {
      hi = u;
    }
    const double slope = der.dp.squaredNorm() + (der.p - xy).dot(der.ddp);
    double next = slope > 0 ? u - gu / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const double step = next - u;
    u = next;
    gu = g(u, &der);
    if (std::abs(step) < 1e-10) break;
  }
  Projection result;
  result.foot = MakePathPoint(u, der, segment);
  result.d_m = Cross(der.dp.normalized(), xy - der.p);
  return result;
}

FrenetState FrenetPath::ToFrenet(const CartesianState& state) const {
  const Projection proj = Project(Point(state.x_m, state.y_m));
  FrenetState out;
  out.s_m = proj.foot.s_m;
  out.d_m = proj.d_m;
  out.heading_error_rad = WrapAngle(state.yaw_rad - proj.foot.heading_rad);
  const double metric = std::max(kMinMetricFactor, 1.0 - proj.foot.curvature_per_m * proj.d_m);
  out.s_dot_mps = state.speed_mps * std::cos(out.heading_error_rad) / metric;
  out.d_dot_mps = state.speed_mps * std::sin(out.heading_error_rad);
  return out;
}

CartesianState FrenetPath::ToCartesian(const FrenetState& state) const {
  const PathPoint foot = Evaluate(state.s_m);
  const Point normal(-std::sin(foot.heading_rad), std::cos(foot.heading_rad));
  const Point xy = foot.xy + state.d_m * normal;
  const double metric = std::max(kMinMetricFactor, 1.0 - foot.curvature_per_m * state.d_m);
  const double along = state.s_dot_mps * metric;
  CartesianState out;
  out.x_m = xy.x();
  out.y_m = xy.y();
  out.speed_mps = std::hypot(along, state.d_dot_mps);
  out.yaw_rad = WrapAngle(foot.heading_rad + std::atan2(state.d_dot_mps, along));
  return out;
}

}  // namespace aida::geometry
