// A dataset converted to the INTERACTION layout (`aida convert ngsim|highd`): per scenario a lanelet2 map
// of straight lanelets and one or more recordings of track rows, with the dataset's own lead annotation
// kept beside them as the cross-check of our lead detection (preprocess/recorded_leads.h).
#pragma once

#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "interaction/interaction_writer.h"

namespace aida::interaction {

struct ConvertedRecording {
  std::string name;            // vehicle_tracks_NNN
  std::vector<TrackRow> rows;  // sorted by (track_id, frame_id)
  // The dataset's preceding vehicle of each row as a converted track id (0 for none or a vehicle not in the
  // recording).
  std::vector<int> preceding_track_id;
  nlohmann::json summary;
};

struct ConvertedScenario {
  std::string name;  // e.g. NGSIM_I-80, HIGHD_01
  std::vector<ConvertedRecording> recordings;
  std::vector<OsmWay> ways;
  std::vector<OsmLanelet> lanelets;
  std::set<long> lanelet_ids;
  nlohmann::json lanes;  // per lane: lanelet id, centre y, width, x range
};

// Adds a straight lanelet from x_from_m to x_to_m (the direction of travel: x_to_m < x_from_m drives
// towards -x) between the lines y = left_y_m and y = right_y_m (left and right of the direction of travel),
// outer edges tagged road_border, and records it in `lanes` under `lane`.
void AddStraightLanelet(ConvertedScenario& s, const std::string& lane, long lanelet_id, double x_from_m, double x_to_m, double left_y_m,
                        double right_y_m, bool left_is_border, bool right_is_border);

// Heading of a converted row: atan2(vy, vx) kept within max_deviation_rad of the road's direction
// `road_rad` (a lane change, not a U-turn), and the road's direction below 1 m/s (a stopped car keeps it).
double ConvertedHeading(double vx_mps, double vy_mps, double road_rad, double max_deviation_rad = 0.3);

}  // namespace aida::interaction
