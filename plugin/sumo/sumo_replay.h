// Replayed leads in SUMO: recorded car-following episodes put on SUMO test tracks (one straight road per
// episode, all in one simulation), the lead replaying its recorded motion through setSpeed and the ego
// driven by a model through the AgentController. The SUMO counterpart of the Frenet simulator: the same
// recorded episodes and metrics, with SUMO's own integration, leader detection and collision detection
// (--collision.mingap-factor 0: any bumper overlap). Motion is longitudinal (one lane; d is not simulated).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "frenet_sim/frenet_simulator.h"

namespace aida::sumo {

struct SumoReplayOptions {
  std::filesystem::path work_dir;  // network, routes and SUMO logs are written here
  std::uint64_t seed = 0;
  int speed_mode = 0;  // of the ego (see ControllerOptions)
  // In sumo-gui, in this process (SumoSession's gui; needs a display): the same run, watched; gui_delay_ms
  // slows each step for the eye.
  bool gui = false;
  int gui_delay_ms = 0;
};

struct SumoReplayResult {
  int dataset_episode = 0;
  int steps = 0;                  // compared states, including the initial one
  double ade_m = 0;               // mean |s_sim - s_recorded| of the ego centre
  std::vector<double> deviation_m;
  double lead_max_error_m = 0;    // replayed lead against its recording (the replay's own accuracy)
  double min_gap_m = 0;           // minimum bumper gap
  bool collision = false;         // SUMO reported a collision of the ego with its lead
  // The episode ends at the first collision: unlike the Frenet simulator (which runs through the overlap, as
  // the paper's does), SUMO keeps the order of the vehicles on a lane, so an ego cannot drive through its
  // lead; the ADE here is therefore over the steps before contact.
  double first_collision_s = -1;
};

// Replays `episodes` with the ego driven by the model file `model`. Throws InputError for a bad model or
// when SUMO or netconvert fail.
std::vector<SumoReplayResult> ReplayInSumo(const std::vector<frenet_sim::ReplayEpisode>& episodes, const std::string& model,
                                           const SumoReplayOptions& options);

}  // namespace aida::sumo
