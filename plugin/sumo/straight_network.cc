#include "sumo/straight_network.h"

#include <fmt/core.h>

#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "sumo/netconvert.h"

namespace aida::sumo {
namespace fs = std::filesystem;

fs::path BuildStraightNetwork(const fs::path& dir, const StraightNetworkSpec& spec) {
  if (spec.num_roads < 1 || spec.lanes < 1 || !(spec.length_m > 0)) {
    throw InputError({"straight network", 0, ""}, "needs at least one road and lane and a positive length");
  }
  fs::create_directories(dir);
  std::string nodes = "<nodes>\n", edges = "<edges>\n";
  for (int k = 0; k < spec.num_roads; ++k) {
    const double y = k * spec.spacing_m;
    nodes += fmt::format("  <node id=\"a{0}\" x=\"0\" y=\"{1}\"/>\n  <node id=\"b{0}\" x=\"{2}\" y=\"{1}\"/>\n", k, y, spec.length_m);
    edges += fmt::format("  <edge id=\"road{0}\" from=\"a{0}\" to=\"b{0}\" numLanes=\"{1}\" speed=\"{2}\"/>\n", k, spec.lanes,
                         spec.speed_limit_mps);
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
