// Planar polylines (lane centrelines and SUMO lane shapes): length and point distance.
#pragma once

#include <vector>

#include "geometry/polygon.h"

namespace aida::geometry {

// Sum of the segment lengths, metres; 0 for fewer than two vertices.
double PolylineLength(const std::vector<Point>& line);

// Euclidean distance from `p` to the nearest point of `line` (segments included, not only vertices).
// `line` must have at least one vertex.
double DistanceToPolyline(const Point& p, const std::vector<Point>& line);

}  // namespace aida::geometry
