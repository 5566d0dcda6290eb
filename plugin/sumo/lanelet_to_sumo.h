// lanelet2 map (as INTERACTION ships it) -> SUMO network, so a model can drive SUMO vehicles on the map of a
// recording: the inverse of recorder/lanelet_export.h.
//
// Grouping. Lanelets side by side in one direction form one SUMO edge: lanelet B lies left of lanelet A when
// A's left bound is B's right bound, as the same way or as a coincident polyline (every vertex of each within
// kCoincidentBound_m of the other, same end points), running the same way. Lane index 0 is the rightmost
// lanelet of the chain. Lanelet B succeeds lanelet A when B's first bound nodes are A's last bound nodes
// (node ids, as lanelet2 defines succession); each succession becomes one lane-to-lane connection, and
// nothing else is connected (no guessed connections, no turnarounds).
//
// Geometry. Each SUMO lane's shape is its lanelet's centreline (interaction::CentrelineOfBounds) and its width
// the lanelet's mean width (area between the bounds / centreline length). The edge shape is the middle of the
// edge's outer bounds. Every junction gets an explicit shape through the end points of the bounds that meet
// there (a segment across the road for a plain continuation), so netconvert does not cut lanes back at
// junctions: lane shapes come out equal to the centrelines (to the 1 mm output precision). Network
// coordinates are the map's metres (no offset normalisation).
//
// What SUMO cannot represent exactly:
//  - SUMO gives every lane of an edge one length, the mean of its lane shapes' lengths (netconvert). On a
//    curve of radius R a lane whose centre lies `offset` to the left of the edge's mean lane has
//    length_m / shape_length_m = 1 + offset / R (e.g. +-0.58 % for lanes 1.75 m either side at R = 300 m).
//    SUMO places a position `pos` at arc length pos * shape_length_m / length_m along the shape, so a point
//    at arc length s along a lanelet centreline is SUMO position s * length_m / shape_length_m.
//  - A junction gets internal lanes of SUMO's minimum length 0.1 m (POSITION_EPS) even where lanes continue
//    seamlessly, so driving across k junctions adds 0.1 k m to the distance SUMO counts (positions on the
//    normal lanes are unaffected).
//  - A lane has one width; a lanelet that widens or narrows gets its mean width.
//  - Where the bound end points meeting at a junction do not lie on one line (edges that share only some end
//    nodes, at an angle), the junction shape is their convex hull, and netconvert cuts a lane back where it
//    enters the hull before its end. Without explicit junction shapes netconvert would cut 0.15 m at every
//    curved continuation and about 4 m where the lane count changes (measured on the merging_zs export).
//  - Every lanelet becomes a vehicle lane, whatever its subtype (crosswalks included).
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "interaction/lanelet_map.h"

namespace aida::sumo {

// Two bounds closer than this everywhere are one line (maps drawn by hand or exported with rounding).
inline constexpr double kCoincidentBound_m = 0.02;
// A lanelet narrower than this on average is a drawing error (bounds on top of each other or crossed): no
// road user fits (a bicycle is about 0.65 m wide).
inline constexpr double kMinLaneWidth_m = 0.5;

struct LaneletToSumoOptions {
  double speed_mps = 13.89;               // speed limit of every lane (our map reader carries no speed limits)
  std::string netconvert = "netconvert";  // program, searched on PATH when it holds no '/'
};

struct SumoLane {
  std::string id;       // "<edge id>_<index>"
  std::string edge_id;  // "ll_<lanelet ids of the edge, right to left, joined by '_'>"
  int index = 0;        // 0 = rightmost
  long lanelet_id = 0;
  double length_m = 0;        // SUMO's lane length (the range of vehicle positions), see the header comment
  double shape_length_m = 0;  // length of the lane's polyline in the network
  double width_m = 0;
};

struct LaneletNetwork {
  std::filesystem::path net_file;
  std::map<long, std::string> lane_of_lanelet;  // lanelet id -> SUMO lane id
  std::map<std::string, SumoLane> lanes;        // SUMO lane id -> lane (every lane of the network)
  int num_edges = 0, num_junctions = 0, num_connections = 0;

  // The SUMO lane of a lanelet; AIDA_ASSERTs that the lanelet was in the converted map.
  const SumoLane& LaneOf(long lanelet_id) const;
};

// Converts `map` into the SUMO network `net_file` (normally "<name>.net.xml"). Beside it, in the same
// directory, go the plain XML that netconvert reads ("<name>.nod.xml", ".edg.xml", ".con.xml") and
// netconvert's output ("<name>.netconvert.log"); the base name is `net_file` without ".net.xml" (or without
// its extension). netconvert writes into a temporary file in that directory which is renamed over
// `net_file` only when it succeeded, so a reader never sees a half-written network and a failed run leaves
// an older `net_file` untouched.
//
// netconvert runs with pinned options: no turnarounds, no offset normalisation, junction corner detail 0, no
// turn speed limit, precision 3 decimals, no XML validation (the input is ours), seed 1.
//
// Throws InputError naming map.source and, where one is to blame, the lanelet id:
//  - the map has no lanelets, or options.speed_mps is not positive (field "speed_mps");
//  - a lanelet's mean width is below kMinLaneWidth_m (zero or negative width);
//  - two lanelets claim to lie immediately left (or right) of the same lanelet;
//  - netconvert cannot be started or fails (the message quotes netconvert's errors; the log names the rest);
//  - an output file cannot be written.
LaneletNetwork ConvertLaneletMapToSumo(const interaction::LaneletMap& map, const std::filesystem::path& net_file,
                                       const LaneletToSumoOptions& options = {});

}  // namespace aida::sumo
