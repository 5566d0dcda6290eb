// Integration tests of the lanelet2 -> SUMO conversion: every network netconvert builds is loaded into SUMO
// (libsumo in-process, no TraCI server), and each lanelet's SUMO lane is checked against the lanelet itself
// (its centreline, length, width and successors) or, for the round trip, against the SUMO lane it was
// exported from.
#include "sumo/lanelet_to_sumo.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include "core/atomic_file.h"
#include "core/error.h"
#include "geometry/polyline.h"
#include "interaction/interaction_writer.h"
#include "interaction/lanelet_map.h"
#include "recorder/lanelet_export.h"
#include "recorder/scenario_spec.h"
#include "sumo/sumo_session.h"
#include "test_util/synthetic_road.h"

namespace aida::sumo {
namespace {

namespace fs = std::filesystem;
using geometry::DistanceToPolyline;
using geometry::Point;
using geometry::PolylineLength;
using testing::kLaneWidth_m;

// Lane shapes are the lanelet centrelines; netconvert rounds to 1 mm. The brief's bounds: 5 cm on straight
// roads, 10 cm on curves; lengths within 0.5 %.
constexpr double kStraightShapeTolerance_m = 0.05;
constexpr double kArcShapeTolerance_m = 0.1;
constexpr double kLengthTolerance = 0.005;
// netconvert writes lengths and widths with 3 decimals.
constexpr double kOutputRounding_m = 0.0005 + 1e-9;

// Largest distance from a vertex of `points` to the polyline `line`.
double MaxDistance(const std::vector<Point>& points, const std::vector<Point>& line) {
  double worst = 0;
  for (const Point& p : points) worst = std::max(worst, DistanceToPolyline(p, line));
  return worst;
}

// Every lane of the network as SUMO loaded it.
std::map<std::string, LaneGeometry> LoadLanes(const fs::path& net_file) {
  std::vector<std::string> args = PinnedSumoOptions(1);
  args.insert(args.end(), {"--net-file", net_file.string()});
  SumoSession session(args);
  std::map<std::string, LaneGeometry> lanes;
  for (const std::string& id : session.LaneIds()) lanes[id] = session.Lane(id);
  return lanes;
}

// Normal lanes reached from `id`, through internal junction lanes.
std::set<std::string> NextNormalLanes(const std::map<std::string, LaneGeometry>& lanes, const std::string& id) {
  std::set<std::string> next;
  for (const std::string& s : lanes.at(id).successors) {
    if (s[0] == ':') {
      const std::set<std::string> further = NextNormalLanes(lanes, s);
      next.insert(further.begin(), further.end());
    } else {
      next.insert(s);
    }
  }
  return next;
}

// Checks each lanelet's SUMO lane: shape along the centreline (both ways, so a shortened lane fails), shape
// length, width, and exactly the successor lanelets' lanes as next lanes. Returns SUMO's lanes.
std::map<std::string, LaneGeometry> CheckLanesFollowLanelets(const interaction::LaneletMap& map,
                                                             const LaneletNetwork& network, double tolerance_m) {
  const std::map<std::string, LaneGeometry> lanes = LoadLanes(network.net_file);
  for (const interaction::Lanelet& l : map.lanelets) {
    SCOPED_TRACE("lanelet " + std::to_string(l.id));
    const SumoLane& converted = network.LaneOf(l.id);
    const auto found = lanes.find(converted.id);
    if (found == lanes.end()) {
      ADD_FAILURE() << "SUMO has no lane " << converted.id;
      continue;
    }
    const LaneGeometry& lane = found->second;
    EXPECT_LT(MaxDistance(l.centreline_m, lane.shape_m), tolerance_m);
    EXPECT_LT(MaxDistance(lane.shape_m, l.centreline_m), tolerance_m);
    const double centreline_m = PolylineLength(l.centreline_m);
    EXPECT_NEAR(PolylineLength(lane.shape_m), centreline_m, kLengthTolerance * centreline_m);
    EXPECT_NEAR(converted.shape_length_m, PolylineLength(lane.shape_m), 1e-9);
    EXPECT_NEAR(converted.length_m, lane.length_m, kOutputRounding_m);
    std::set<std::string> expected;
    for (const interaction::Lanelet& next : map.lanelets) {
      if (next.left_first_node == l.left_last_node && next.right_first_node == l.right_last_node) {
        expected.insert(network.lane_of_lanelet.at(next.id));
      }
    }
    EXPECT_EQ(NextNormalLanes(lanes, converted.id), expected);
  }
  return lanes;
}

TEST(LaneletToSumo, StraightTwoLaneRoadGivesOneTwoLaneEdgePerLaneletPairOnTheCentrelines) {
  const testing::TempDir dir;
  testing::WriteStraightRoad(dir / "straight.osm", /*num_lanes=*/2, /*length_m=*/150.0, /*lanelets_per_lane=*/3);
  const interaction::LaneletMap map = interaction::ReadLaneletMap(dir / "straight.osm");
  const LaneletNetwork network = ConvertLaneletMapToSumo(map, dir / "straight.net.xml");
  EXPECT_EQ(network.num_edges, 3);
  EXPECT_EQ(network.num_connections, 4);  // 2 junctions x 2 lanes
  EXPECT_TRUE(fs::exists(dir / "straight.nod.xml") && fs::exists(dir / "straight.edg.xml") &&
              fs::exists(dir / "straight.con.xml") && fs::exists(dir / "straight.netconvert.log"));
  for (int k = 0; k < 3; ++k) {
    const SumoLane& right = network.LaneOf(1000 + k);
    const SumoLane& left = network.LaneOf(2000 + k);
    EXPECT_EQ(right.edge_id, left.edge_id);
    EXPECT_EQ(right.index, 0);
    EXPECT_EQ(left.index, 1);
  }
  const auto lanes = CheckLanesFollowLanelets(map, network, kStraightShapeTolerance_m);
  for (const interaction::Lanelet& l : map.lanelets) {
    SCOPED_TRACE("lanelet " + std::to_string(l.id));
    const LaneGeometry& lane = lanes.at(network.lane_of_lanelet.at(l.id));
    // On a straight road SUMO's length is the centreline's (50 m) and the width the lanelet's.
    EXPECT_NEAR(lane.length_m, PolylineLength(l.centreline_m), kLengthTolerance * PolylineLength(l.centreline_m));
    EXPECT_NEAR(lane.length_m, 50.0, kOutputRounding_m);
    EXPECT_NEAR(lane.width_m, kLaneWidth_m, kOutputRounding_m);
    EXPECT_NEAR(lane.shape_m.front().y(), (l.id / 1000 - 0.5) * kLaneWidth_m, kOutputRounding_m);
  }
}

TEST(LaneletToSumo, GentleArcKeepsCentrelinesAndSumoGivesBothLanesTheirMeanLength) {
  const double radius_m = 300.0, length_m = 150.0;
  const testing::TempDir dir;
  testing::WriteArcRoad(dir / "arc.osm", /*num_lanes=*/2, radius_m, length_m, /*lanelets_per_lane=*/2);
  const interaction::LaneletMap map = interaction::ReadLaneletMap(dir / "arc.osm");
  const LaneletNetwork network = ConvertLaneletMapToSumo(map, dir / "arc.net.xml");
  EXPECT_EQ(network.num_edges, 2);
  EXPECT_EQ(network.num_connections, 2);
  const auto lanes = CheckLanesFollowLanelets(map, network, kArcShapeTolerance_m);
  // SUMO gives all lanes of an edge one length, the mean of the lane shapes: for lanes of radius
  // r_i = R - (i + 1/2) w over the angle theta that is theta (R - w), so lane i's length over its shape's
  // length is (R - w) / (R - (i + 1/2) w): -0.59 % for the outer lane, +0.59 % for the inner one.
  const double angle_rad = length_m / radius_m / 2;
  for (const interaction::Lanelet& l : map.lanelets) {
    SCOPED_TRACE("lanelet " + std::to_string(l.id));
    const int i = static_cast<int>(l.id / 1000) - 1;
    const LaneGeometry& lane = lanes.at(network.lane_of_lanelet.at(l.id));
    EXPECT_NEAR(PolylineLength(lane.shape_m), angle_rad * (radius_m - (i + 0.5) * kLaneWidth_m), 0.01);
    EXPECT_NEAR(lane.length_m, angle_rad * (radius_m - kLaneWidth_m), 0.01);
    EXPECT_NEAR(lane.length_m / PolylineLength(lane.shape_m), (radius_m - kLaneWidth_m) / (radius_m - (i + 0.5) * kLaneWidth_m),
                1e-4);
  }
}

// A two-way road whose directions share their middle line (one way per piece, drawn eastwards): lanelet
// 10 + k drives east on y in [0, 3.5], lanelet 20 + k west on [3.5, 7]. The two directions meet at shared
// nodes, so their lanelets end at common junctions but must neither merge into one edge nor be connected
// (no turnarounds, no guessed connections).
TEST(LaneletToSumo, TwoWayRoadWithSharedMiddleLineKeepsDirectionsApart) {
  const testing::TempDir dir;
  std::vector<interaction::OsmWay> ways;
  std::vector<interaction::OsmLanelet> lanelets;
  for (int k = 0; k < 2; ++k) {
    for (int b = 0; b < 3; ++b) {
      ways.push_back({100L * (k + 1) + b,
                      {{50.0 * k, 3.5 * b}, {50.0 * k + 25, 3.5 * b}, {50.0 * k + 50, 3.5 * b}},
                      b == 1 ? "line_thin" : "road_border",
                      b == 1 ? "solid" : ""});
    }
    lanelets.push_back({10L + k, 100L * (k + 1) + 1, 100L * (k + 1), "road"});
    lanelets.push_back({20L + k, 100L * (k + 1) + 1, 100L * (k + 1) + 2, "road"});
  }
  interaction::WriteLaneletOsm(dir / "two_way.osm", ways, lanelets);
  const interaction::LaneletMap map = interaction::ReadLaneletMap(dir / "two_way.osm");
  const LaneletNetwork network = ConvertLaneletMapToSumo(map, dir / "two_way.net.xml");
  EXPECT_EQ(network.num_edges, 4);
  EXPECT_EQ(network.num_connections, 2);  // 10 -> 11 and 21 -> 20
  EXPECT_NE(network.LaneOf(10).edge_id, network.LaneOf(20).edge_id);
  const auto lanes = CheckLanesFollowLanelets(map, network, kStraightShapeTolerance_m);
  // Westbound lanes run from x = 50 to 0 (or 100 to 50).
  EXPECT_GT(lanes.at(network.lane_of_lanelet.at(20)).shape_m.front().x(),
            lanes.at(network.lane_of_lanelet.at(20)).shape_m.back().x());
}

// Lanelet 2 starts where lanelet 1 ends on the right bound only (its left bound starts 0.2 m further left,
// at another node): it is no successor, and netconvert, which would guess a connection between the two
// edges meeting at that junction, must not get to.
TEST(LaneletToSumo, LaneletsSharingOneEndNodeOnlyAreNotConnected) {
  const testing::TempDir dir;
  const std::vector<interaction::OsmWay> ways = {{1, {{0, 0}, {50, 0}}, "road_border", ""},
                                                 {2, {{0, 3.5}, {50, 3.5}}, "road_border", ""},
                                                 {3, {{50, 0}, {100, 0}}, "road_border", ""},
                                                 {4, {{50, 3.7}, {100, 3.7}}, "road_border", ""}};
  interaction::WriteLaneletOsm(dir / "touching.osm", ways, {{1, 2, 1, "road"}, {2, 4, 3, "road"}});
  const interaction::LaneletMap map = interaction::ReadLaneletMap(dir / "touching.osm");
  const LaneletNetwork network = ConvertLaneletMapToSumo(map, dir / "touching.net.xml");
  EXPECT_EQ(network.num_junctions, 3);
  EXPECT_EQ(network.num_connections, 0);
  const auto lanes = CheckLanesFollowLanelets(map, network, kStraightShapeTolerance_m);
  EXPECT_NEAR(lanes.at(network.lane_of_lanelet.at(2)).width_m, 3.7, kOutputRounding_m);
}

// The committed merging_zs network, exported to lanelet2 over the recorded region as `aida generate` does,
// converts back to lanes on the original shapes: the groups' straight main-road lanes are checked against
// the original SUMO lanes, every lanelet against its own centreline and successors.
TEST(LaneletToSumo, RoundTripOfTheMergingZsExportReproducesTheMainRoadLanes) {
  const char* root = std::getenv("AIDA_SOURCE_DIR");
  const recorder::ScenarioSpec spec =
      recorder::ReadScenarioSpec(fs::path(root ? root : ".") / "scenarios/merging_zs/scenario.json");
  std::vector<LaneGeometry> original;
  {
    std::vector<std::string> args = PinnedSumoOptions(1);
    args.insert(args.end(), {"--net-file", spec.net_file.string()});
    const SumoSession session(args);
    for (const std::string& id : session.LaneIds()) original.push_back(session.Lane(id));
  }
  const recorder::LaneletExport exported = recorder::ExportLanelets(original, spec.region, spec.groups);
  const testing::TempDir dir;
  interaction::WriteLaneletOsm(dir / "merging.osm", exported.ways, exported.lanelets);
  const interaction::LaneletMap map = interaction::ReadLaneletMap(dir / "merging.osm");
  const LaneletNetwork network = ConvertLaneletMapToSumo(map, dir / "merging.net.xml");
  CheckLanesFollowLanelets(map, network, kStraightShapeTolerance_m);

  const std::map<std::string, LaneGeometry> lanes = LoadLanes(network.net_file);
  std::map<std::string, std::string> edge_of_original;
  int checked = 0;
  for (const auto& [group, ids] : spec.groups) {
    for (const std::string& id : ids) {
      SCOPED_TRACE(group + " lane " + id);
      const std::vector<Point>& shape = exported.clipped_shape_m.at(id);
      const SumoLane& converted = network.LaneOf(exported.lanelet_of_lane.at(id));
      const LaneGeometry& lane = lanes.at(converted.id);
      EXPECT_LT(MaxDistance(shape, lane.shape_m), kStraightShapeTolerance_m);
      EXPECT_LT(MaxDistance(lane.shape_m, shape), kStraightShapeTolerance_m);
      EXPECT_NEAR(lane.length_m, PolylineLength(shape), kLengthTolerance * PolylineLength(shape));
      // Lanes of one original edge share one converted edge, in the original order.
      const std::string original_edge = id.substr(0, id.rfind('_'));
      const auto [it, inserted] = edge_of_original.emplace(original_edge, converted.edge_id);
      if (!inserted) {
        EXPECT_EQ(converted.edge_id, it->second);
      }
      EXPECT_EQ(converted.index, std::stoi(id.substr(id.rfind('_') + 1)));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 8);
  // The acceleration lanes (3 lanes, the ramp lane 0 ending) and the main lanes after them (2 lanes).
  EXPECT_EQ(network.LaneOf(exported.lanelet_of_lane.at("wb_acc_0")).edge_id,
            network.LaneOf(exported.lanelet_of_lane.at("wb_acc_1")).edge_id);
  EXPECT_TRUE(lanes.at(network.LaneOf(exported.lanelet_of_lane.at("wb_acc_0")).id).successors.empty());
}

// The what() of the InputError `convert` throws, or "" when it throws none.
template <typename F>
std::string InputErrorOf(F&& convert) {
  try {
    convert();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(LaneletToSumo, MapWithoutLaneletsIsAnInputErrorNamingTheMap) {
  const testing::TempDir dir;
  interaction::WriteLaneletOsm(dir / "empty.osm", {{1, {{0, 0}, {10, 0}}}}, {});
  const interaction::LaneletMap map = interaction::ReadLaneletMap(dir / "empty.osm");
  const std::string message = InputErrorOf([&] { ConvertLaneletMapToSumo(map, dir / "empty.net.xml"); });
  EXPECT_NE(message.find((dir / "empty.osm").string()), std::string::npos) << message;
  EXPECT_NE(message.find("no lanelets"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir / "empty.net.xml"));
}

TEST(LaneletToSumo, LaneletWithCoincidentBoundsIsAnInputErrorNamingMapAndLanelet) {
  const testing::TempDir dir;
  // Lanelet 1 is a proper 3.5 m lane; lanelet 2's bounds are two ways on the same points (zero width).
  const std::vector<interaction::OsmWay> ways = {{11, {{0, 0}, {50, 0}}, "road_border", ""},
                                                 {12, {{0, 3.5}, {50, 3.5}}, "road_border", ""},
                                                 {13, {{0, 10}, {50, 10}}, "road_border", ""},
                                                 {14, {{0, 10}, {50, 10}}, "road_border", ""}};
  interaction::WriteLaneletOsm(dir / "flat.osm", ways, {{1, 12, 11, "road"}, {2, 14, 13, "road"}});
  const interaction::LaneletMap map = interaction::ReadLaneletMap(dir / "flat.osm");
  const std::string message = InputErrorOf([&] { ConvertLaneletMapToSumo(map, dir / "flat.net.xml"); });
  EXPECT_NE(message.find((dir / "flat.osm").string()), std::string::npos) << message;
  EXPECT_NE(message.find("lanelet 2:"), std::string::npos) << message;
  EXPECT_NE(message.find("mean width of"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir / "flat.net.xml"));
}

TEST(LaneletToSumo, FailingNetconvertIsAnInputErrorAndLeavesAnOlderNetworkUntouched) {
  const testing::TempDir dir;
  testing::WriteStraightRoad(dir / "road.osm", 1, 50.0);
  const interaction::LaneletMap map = interaction::ReadLaneletMap(dir / "road.osm");
  WriteFileAtomically(dir / "road.net.xml", [](std::ostream& out) { out << "older network"; });
  LaneletToSumoOptions failing;
  failing.netconvert = "false";  // exits with status 1, no output
  std::string message = InputErrorOf([&] { ConvertLaneletMapToSumo(map, dir / "road.net.xml", failing); });
  EXPECT_NE(message.find((dir / "road.osm").string()), std::string::npos) << message;
  EXPECT_NE(message.find("netconvert failed (exit status 1)"), std::string::npos) << message;
  EXPECT_EQ(ReadWholeFile(dir / "road.net.xml"), "older network");

  LaneletToSumoOptions missing;
  missing.netconvert = "aida-no-such-netconvert";
  message = InputErrorOf([&] { ConvertLaneletMapToSumo(map, dir / "road.net.xml", missing); });
  EXPECT_NE(message.find("cannot start 'aida-no-such-netconvert'"), std::string::npos) << message;
  EXPECT_EQ(ReadWholeFile(dir / "road.net.xml"), "older network");
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();  // no temporary left
  }
}

// netconvert's error lines are quoted (a stand-in program prints a warning and an error, as netconvert does),
// and a speed netconvert would abort on (an assertion in 1.15) is refused before netconvert runs.
TEST(LaneletToSumo, NetconvertErrorLinesAreQuotedAndABadSpeedIsRefused) {
  const testing::TempDir dir;
  testing::WriteStraightRoad(dir / "road.osm", 1, 50.0);
  const interaction::LaneletMap map = interaction::ReadLaneletMap(dir / "road.osm");
  const fs::path fake = dir / "fake-netconvert";
  {
    std::ofstream script(fake);
    script << "#!/bin/sh\necho 'Warning: a warning'\necho 'Error: the fake refuses.' >&2\nexit 1\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  LaneletToSumoOptions options;
  options.netconvert = fake.string();
  std::string message = InputErrorOf([&] { ConvertLaneletMapToSumo(map, dir / "road.net.xml", options); });
  EXPECT_NE(message.find("netconvert failed (exit status 1): Error: the fake refuses."), std::string::npos) << message;
  EXPECT_EQ(message.find("a warning"), std::string::npos) << message;
  EXPECT_NE(message.find((dir / "road.netconvert.log").string()), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir / "road.net.xml"));

  LaneletToSumoOptions bad_speed;
  bad_speed.speed_mps = -1;
  message = InputErrorOf([&] { ConvertLaneletMapToSumo(map, dir / "road.net.xml", bad_speed); });
  EXPECT_NE(message.find("speed_mps"), std::string::npos) << message;
  EXPECT_NE(ReadWholeFile(dir / "road.netconvert.log").find("the fake refuses"), std::string::npos);  // not rerun
}

}  // namespace
}  // namespace aida::sumo
