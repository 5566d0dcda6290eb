// lanelet2 OSM map, read and built into the lane network preprocessing uses (Frenet paths of every lane)
// and one box matched against it.
#include "fuzz_input.h"
#include "interaction/lanelet_map.h"
#include "preprocess/lane_network.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return aida::fuzz::Guarded([&] {
    const auto path = aida::fuzz::WriteScratch("map.osm", aida::fuzz::AsText(data, size));
    const aida::preprocess::LaneNetwork network(aida::interaction::ReadLaneletMap(path));
    std::vector<aida::geometry::Point> a, b;
    for (const aida::preprocess::Lane& lane : network.lanes()) {
      const double s_m = 0.5 * lane.path.length_m();
      const aida::geometry::Point p = lane.path.Evaluate(s_m).xy;
      lane.path.Project(p);
      network.MatchBox({p, p + aida::geometry::Point(1, 0), p + aida::geometry::Point(1, 1), p + aida::geometry::Point(0, 1)}, a, b);
    }
  });
}
