// Straight SUMO test-track networks, built with netconvert from plain XML: `num_roads` parallel one-way
// roads along +x (road k at y = k * spacing, edge id "road<k>", lanes "road<k>_<i>"), far enough apart
// that vehicles on different roads never interact. With `segment_length_m`, each road is a chain of edges
// "road<k>.<j>" of that length (j from 0 at x = 0), as imported highways are: SUMO's per-vehicle step cost
// includes the edge transitions and the look-ahead over the next edges. The closed loop uses them to replay recorded episodes
// (one road each) and for the 1000-vehicle benchmark; tests use them for oracle runs.
#pragma once

#include <filesystem>
#include <string>

namespace aida::sumo {

struct StraightNetworkSpec {
  int num_roads = 1;
  int lanes = 1;
  double length_m = 1000;
  double speed_limit_mps = 40;
  double spacing_m = 50;
  double segment_length_m = 0;  // 0: one edge per road
};

// The edge of road `road` holding x = `x_m` and the position on it (0 <= pos < segment length).
struct StraightPosition {
  std::string edge;
  double pos_m = 0;
};
StraightPosition PositionOnStraightRoad(const StraightNetworkSpec& spec, int road, double x_m);
// Edge ids of road `road` from the one holding `x_m` to its end: a route for a vehicle departing there.
std::string RouteFromStraightPosition(const StraightNetworkSpec& spec, int road, double x_m);

// Writes <dir>/straight.{nod,edg}.xml and builds <dir>/straight.net.xml (atomically); returns the net path.
// Throws InputError quoting netconvert's log when it fails.
std::filesystem::path BuildStraightNetwork(const std::filesystem::path& dir, const StraightNetworkSpec& spec);

}  // namespace aida::sumo
