// Straight SUMO test-track networks, built with netconvert from plain XML: `num_roads` parallel one-way
// roads along +x (road k at y = k * spacing, edge id "road<k>", lanes "road<k>_<i>"), far enough apart
// that vehicles on different roads never interact. The closed loop uses them to replay recorded episodes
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
};

// Writes <dir>/straight.{nod,edg}.xml and builds <dir>/straight.net.xml (atomically); returns the net path.
// Throws InputError quoting netconvert's log when it fails.
std::filesystem::path BuildStraightNetwork(const std::filesystem::path& dir, const StraightNetworkSpec& spec);

}  // namespace aida::sumo
