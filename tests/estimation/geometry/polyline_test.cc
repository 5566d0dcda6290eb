#include "geometry/polyline.h"

#include <gtest/gtest.h>

#include <cmath>

namespace aida::geometry {
namespace {

TEST(PolylineLength, SumsSegments) {
  EXPECT_DOUBLE_EQ(PolylineLength({{0, 0}, {3, 4}, {3, 10}}), 11.0);
  EXPECT_EQ(PolylineLength({{1, 1}}), 0.0);
  // A fine chord approximation of a quarter circle of radius 10 tends to 5 pi.
  std::vector<Point> arc;
  for (int k = 0; k <= 1000; ++k) arc.emplace_back(10 * std::cos(k * M_PI / 2000), 10 * std::sin(k * M_PI / 2000));
  EXPECT_NEAR(PolylineLength(arc), 5 * M_PI, 1e-5);
}

TEST(DistanceToPolyline, NearestPointOnSegmentsOrVertices) {
  const std::vector<Point> line = {{0, 0}, {10, 0}, {10, 10}};
  EXPECT_DOUBLE_EQ(DistanceToPolyline({5, 3}, line), 3.0);     // inside the first segment
  EXPECT_DOUBLE_EQ(DistanceToPolyline({13, 5}, line), 3.0);    // inside the second
  EXPECT_DOUBLE_EQ(DistanceToPolyline({-3, -4}, line), 5.0);   // beyond the first vertex
  EXPECT_DOUBLE_EQ(DistanceToPolyline({13, 14}, line), 5.0);   // beyond the last
  EXPECT_DOUBLE_EQ(DistanceToPolyline({7, 0}, line), 0.0);
  EXPECT_DOUBLE_EQ(DistanceToPolyline({2, 2}, {{1, 1}, {1, 1}}), std::sqrt(2.0));  // a repeated vertex
}

}  // namespace
}  // namespace aida::geometry
