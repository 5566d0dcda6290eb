#include "sumo/straight_network.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "sumo/netconvert.h"

namespace aida::sumo {
namespace fs = std::filesystem;
namespace {

int NumSegments(const StraightNetworkSpec& spec) {
  return spec.segment_length_m > 0 ? std::max(1, static_cast<int>(std::ceil(spec.length_m / spec.segment_length_m - 1e-9))) : 1;
}

std::string EdgeId(const StraightNetworkSpec& spec, int road, int segment) {
  return NumSegments(spec) == 1 ? fmt::format("road{}", road) : fmt::format("road{}.{}", road, segment);
}

int SegmentOf(const StraightNetworkSpec& spec, double x_m) {
  if (NumSegments(spec) == 1) return 0;
  return std::clamp(static_cast<int>(std::floor(x_m / spec.segment_length_m)), 0, NumSegments(spec) - 1);
}

}  // namespace

StraightPosition PositionOnStraightRoad(const StraightNetworkSpec& spec, int road, double x_m) {
  const int j = SegmentOf(spec, x_m);
  return {EdgeId(spec, road, j), NumSegments(spec) == 1 ? x_m : x_m - j * spec.segment_length_m};
}

std::string RouteFromStraightPosition(const StraightNetworkSpec& spec, int road, double x_m) {
  std::string route;
  for (int j = SegmentOf(spec, x_m); j < NumSegments(spec); ++j) route += (route.empty() ? "" : " ") + EdgeId(spec, road, j);
  return route;
}

fs::path BuildStraightNetwork(const fs::path& dir, const StraightNetworkSpec& spec) {
  if (spec.num_roads < 1 || spec.lanes < 1 || !(spec.length_m > 0) || !(spec.segment_length_m >= 0)) {
    throw InputError({"straight network", 0, ""}, "needs at least one road and lane, a positive length and a segment length >= 0");
  }
  fs::create_directories(dir);
  std::string nodes = "<nodes>\n", edges = "<edges>\n";
  for (int k = 0; k < spec.num_roads; ++k) {
    const double y = k * spec.spacing_m;
    const int n = NumSegments(spec);
    for (int j = 0; j <= n; ++j) {
      const double x = j == n ? spec.length_m : j * spec.segment_length_m;
      nodes += fmt::format("  <node id=\"n{}_{}\" x=\"{}\" y=\"{}\"/>\n", k, j, x, y);
    }
    for (int j = 0; j < n; ++j) {
      edges += fmt::format("  <edge id=\"{}\" from=\"n{}_{}\" to=\"n{}_{}\" numLanes=\"{}\" speed=\"{}\"/>\n", EdgeId(spec, k, j), k, j, k,
                           j + 1, spec.lanes, spec.speed_limit_mps);
    }
  }
  nodes += "</nodes>\n";
  edges += "</edges>\n";
  WriteFileAtomically(dir / "straight.nod.xml", [&](std::ostream& os) { os << nodes; });
  WriteFileAtomically(dir / "straight.edg.xml", [&](std::ostream& os) { os << edges; });
  const fs::path net = dir / "straight.net.xml", tmp = dir / "straight.net.xml.tmp";
  // Coordinates kept as written (no offset normalisation), so lane positions equal x.
  RunNetconvert({"netconvert", "--node-files", (dir / "straight.nod.xml").string(), "--edge-files", (dir / "straight.edg.xml").string(),
                 "--output-file", tmp.string(), "--offset.disable-normalization", "true", "--no-turnarounds", "true",
                 "--no-warnings", "true"},
                dir / "netconvert.log", "straight network in " + dir.string());
  fs::rename(tmp, net);
  return net;
}

}  // namespace aida::sumo
