// `aida generate`: runs a scenario in-process with libsumo and writes the INTERACTION layout
//   <out>/maps/<name>.osm                                   lanelet2 map of the recorded region
//   <out>/maps/<name>.preprocess.json                       lane groups for `aida preprocess --config`
//   <out>/recorded_trackfiles/<name>/vehicle_tracks_NNN.csv one per recording window
//   <out>/recorded_trackfiles/<name>/drivers_NNN.json       sidecar: each track's SUMO vehicle, true model, parameters
//   <out>/sumo/<name>.rou.xml                               the sampled demand (for reruns and inspection)
// Everything is written atomically; the same seed gives byte-identical files.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "recorder/scenario_spec.h"

namespace aida::recorder {

struct GenerateOptions {
  std::filesystem::path out_dir;
  std::uint64_t seed = 1;
  double demand = 1.0;            // multiplies every flow
  TrackingNoise noise;            // of the recorded positions (default: the scenario's)
  bool record = true;             // false: run SUMO only (the speed baseline)
  bool progress = true;
};

struct GenerateResult {
  long vehicles_inserted = 0;
  long vehicle_steps = 0;
  long rows_recorded = 0;
  long tracks_recorded = 0;
  long collisions = 0;
  double wall_s = 0;
  nlohmann::json summary;  // per-recording rows and tracks, and the figures above
};

GenerateResult Generate(const ScenarioSpec& spec, const GenerateOptions& options);

}  // namespace aida::recorder
