// NGSIM trajectories -> the INTERACTION layout (`aida convert ngsim`), so that preprocessing, training and
// evaluation run on them unchanged. One scenario per NGSIM location; each input file a recording.
//
// Per location: tracks are the maximal runs of consecutive frames of one Vehicle_ID (NGSIM reuses ids, and a
// frame gap never joins two vehicles), renumbered from 1 per recording. Map frame: x = Local_Y (along the
// road, direction of travel), y = -Local_X (left positive), in metres (1 ft = 0.3048 m); the front centre
// moves back by half the length to the vehicle centre. vx, vy are central differences of the centre
// positions (one-sided at a track's ends); psi = atan2(vy, vx), 0 below 1 m/s (a stopped car keeps the
// road's direction) and clamped to +-0.3 rad (a lane change, not a U-turn, on a freeway).
// Map: one straight lanelet per Lane_ID from the smallest to the largest x observed in it, centred on the
// median y of its frames, its bounds midway to the neighbouring lanes' centres (outer bounds: half the
// typical lane spacing); every lanelet in group "dense" (the split group).
// Repeated (Vehicle_ID, Frame_ID) rows: identical repeats are dropped, differing ones keep the first; both
// are counted in the summary.
#pragma once

#include <vector>

#include "interaction/converted_scenario.h"
#include "interaction/ngsim_reader.h"

namespace aida::interaction {

inline constexpr double kFeet_m = 0.3048;

// Converts `files` (each may hold several locations). Throws InputError for a location whose lanes cannot
// be built (fewer than 2 frames in a lane).
std::vector<ConvertedScenario> ConvertNgsim(const std::vector<NgsimFile>& files);

}  // namespace aida::interaction
