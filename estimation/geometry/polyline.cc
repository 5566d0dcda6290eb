#include "geometry/polyline.h"

#include <algorithm>

namespace aida::geometry {

double PolylineLength(const std::vector<Point>& line) {
  double total_m = 0;
  for (std::size_t i = 1; i < line.size(); ++i) total_m += (line[i] - line[i - 1]).norm();
  return total_m;
}

double DistanceToPolyline(const Point& p, const std::vector<Point>& line) {
  // Per segment a + t d, t in [0, 1]: the nearest point has t = clamp((p - a).d / |d|^2).
  double best_m = (p - line.front()).norm();
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Point d = line[i] - line[i - 1];
    const double squared = d.squaredNorm();
    const double t = squared > 0 ? std::clamp((p - line[i - 1]).dot(d) / squared, 0.0, 1.0) : 0.0;
    best_m = std::min(best_m, (line[i - 1] + t * d - p).norm());
  }
  return best_m;
}

}  // namespace aida::geometry
