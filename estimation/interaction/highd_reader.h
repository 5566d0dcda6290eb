// Reader of highD recordings (Krajewski et al. 2018, drone video of German motorways at 25 Hz): per
// recording NN three CSV files with a header line, columns found by name:
//   NN_recordingMeta.csv  id, frameRate, locationId, upperLaneMarkings, lowerLaneMarkings ("y1;y2;..." in m)
//   NN_tracksMeta.csv     id, width (the vehicle's length along x), height (its width), class (Car/Truck),
//                         drivingDirection (1: upper lanes, towards -x; 2: lower lanes, towards +x)
//   NN_tracks.csv         frame, id, x, y, width, height, xVelocity, yVelocity, precedingId (0: none)
// Image frame: x to the right, y downwards, metres; (x, y) is the upper-left corner of the bounding box
// (width along x, height along y). Frames count from 1.
//
// Validation (InputError naming file, line and field): every required column; numbers parse completely and
// are finite; ids and frames integral and >= 1 (precedingId >= 0); sizes > 0; frameRate > 0; directions 1 or
// 2; at least two lane markings per direction, increasing; every track id of the tracks file in the tracks
// meta file; rows sorted by (id, frame), as highD publishes them (a repeated (id, frame) is kept for the
// converter to count, a decreasing frame or an id that reappears after another is an error).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace aida::interaction {

struct HighdRecordingMeta {
  int id = 0, location_id = 0;
  double frame_rate_hz = 25;
  std::vector<double> upper_markings_m, lower_markings_m;  // image y of the lane markings, increasing
};

struct HighdTrackMeta {
  double length_m = 0, width_m = 0;
  std::string vehicle_class;  // "Car", "Truck"
  int driving_direction = 2;  // 1: towards -x (upper lanes), 2: towards +x (lower lanes)
};

struct HighdRow {
  int frame = 0, id = 0, preceding_id = 0;
  double x_m = 0, y_m = 0, box_width_m = 0, box_height_m = 0, vx_mps = 0, vy_mps = 0;
  long line = 0;  // 1-based line in the tracks file
};

struct HighdRecording {
  std::string source;  // the tracks file
  HighdRecordingMeta meta;
  std::map<int, HighdTrackMeta> tracks;
  std::vector<HighdRow> rows;  // sorted by (id, frame)
};

// From the three files' texts and names.
HighdRecording ParseHighd(std::string_view tracks, const std::string& tracks_source, std::string_view tracks_meta,
                          const std::string& tracks_meta_source, std::string_view recording_meta, const std::string& recording_meta_source);

// `tracks_csv` is NN_tracks.csv; NN_tracksMeta.csv and NN_recordingMeta.csv are read from beside it.
HighdRecording ReadHighd(const std::filesystem::path& tracks_csv);

}  // namespace aida::interaction
