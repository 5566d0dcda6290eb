// highD recordings -> the INTERACTION layout (`aida convert highd`), so that preprocessing, training and
// evaluation run on them unchanged. One scenario per recording (HIGHD_NN: each recording has its own image
// frame, so recordings of one location do not share coordinates).
//
// Map frame: x = the bounding box's centre x, y = -(its centre y) (the image's y points down; left of +x
// travel is then +y), metres. Lower carriageway (drivingDirection 2) travels +x, upper (1) -x.
// Resampling: positions and velocities of each track are resampled from the recording's frame rate (25 Hz)
// to 10 Hz by a band-limited filter (interaction/band_limited_resampling.h: low-pass at 3.5 Hz, then
// sampled), at the instants t = k / 10 s of the recording's clock (frame f at (f - 1) / frame rate), so all
// tracks share frames; naive decimation would fold the 5-12.5 Hz tracking jitter onto 0-5 Hz.
// Tracks are the maximal runs of consecutive frames of one id (a frame gap splits one), renumbered from 1;
// identical repeated (id, frame) rows are dropped, differing ones keep the first, both counted.
// psi = atan2(vy, vx) within 0.3 rad of the carriageway's direction (its direction below 1 m/s).
// Map: per carriageway one straight lanelet between each two neighbouring lane markings over the x range of
// the recording, oriented in the direction of travel; every lanelet in group "dense". highD's precedingId
// is kept, at the nearest original frame, as the cross-check of our lead detection.
#pragma once

#include "interaction/converted_scenario.h"
#include "interaction/highd_reader.h"

namespace aida::interaction {

inline constexpr double kConvertedRate_hz = 10.0;

ConvertedScenario ConvertHighd(const HighdRecording& recording);

}  // namespace aida::interaction
