// `aida preprocess`: from INTERACTION track files and a lanelet map to the car-following dataset
// (paper Sec. V-B, DESIGN.md sec. 3).
//
// Per frame: the ego's lanelet by largest box overlap; lanelets chained into the ego's lane along its run of
// successive lanelets; Frenet states on that lane's path; the lead as the nearest vehicle ahead whose
// lanelet is in the same lane, within 60 m bumper to bumper; features (d, dv, tau_inv, v).
// Episodes break on a lane change, a lead change, a track gap, a change of lane group, or a frame without
// car following. Merge/lane-change frames are removed by the logistic-regression classifier; the remaining
// pieces get acceleration labels by central difference and the minimum-length rules; the split group's
// episodes are split train/test by vehicle (preprocess/vehicle_split.h: all episodes of one track on one
// side) with a seeded shuffle of the vehicles.
//
// Every frame of the input appears exactly once: in an episode, or counted under one drop reason.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "interaction/track_csv.h"
#include "preprocess/dataset.h"
#include "preprocess/lane_network.h"
#include "preprocess/scenario_config.h"

namespace aida::preprocess {

struct PreprocessOptions {
  double max_lead_gap_m = 60.0;
  int min_train_steps = 50;        // 5 s
  int min_split_test_steps = 100;  // 10 s, test episodes of the split group (dense)
  int min_other_test_steps = 50;   // 5 s, held-out groups (sparse)
  double train_fraction = 0.7;
  std::uint64_t seed = 0;
  bool merge_filter = true;
  double merge_offset_m = 1.2;        // heuristic: |d| at a segment end beyond this marks a merge
  double merge_head_tail_fraction = 0.3;
  bool progress = true;
};

enum class DropReason : int {
  kNoLane = 0,          // the box overlaps no lanelet
  kLaneNotInGroup,      // the lanelet is in no configured lane group
  kNoLead,              // no vehicle ahead in the same lane
  kLeadBeyondRange,     // nearest lead farther than max_lead_gap_m
  kNonPositiveGap,      // lead box overlaps the ego along s (gap <= 0)
  kMergeClassifier,     // classified as merge / lane change
  kEpisodeTooShort,     // piece shorter than the minimum episode length
  kTestEpisodeTooShort, // split-group test episode shorter than min_split_test_steps
  kCount
};
const char* DropReasonName(DropReason reason);

struct Recording {
  std::string name;  // file stem, e.g. "vehicle_tracks_000"
  interaction::TrackFile tracks;
};

struct PreprocessResult {
  Dataset dataset;   // metadata["summary"] holds the summary below
  nlohmann::json summary;
};

PreprocessResult Preprocess(const LaneNetwork& network, const ScenarioConfig& config,
                            const std::vector<Recording>& recordings, const PreprocessOptions& options);

}  // namespace aida::preprocess
