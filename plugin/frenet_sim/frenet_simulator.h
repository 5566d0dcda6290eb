// The paper's single-agent Frenet simulator for online evaluation (Sec. V-C "Online Evaluation", DESIGN.md
// sec. 5). The lead replays its recorded Frenet track; the ego starts from its recorded state and is driven
// by any DriverAgent:
//   longitudinal a_s from the agent, lateral a_d = -k_d d - k_ddot d_dot (0.01, 0.2),
//   x' = x + v dt + a dt^2 / 2, v' = v + a dt in (s, d) at dt = 0.1 s; the ego never reverses (a step that
//   would make s_dot negative stops it: v' = 0 and s advances by the stopping distance v^2 / (2 |a|)).
// The agent observes the features preprocessing computes (features/car_following_features.h), from the
// simulated ego and the recorded lead. Per episode: deviation from the recorded ego per step and its mean
// (ADE), minimum bumper gap, collision (overlap of the oriented bounding boxes, heading atan2(d_dot, s_dot)
// relative to the lane, in the Frenet plane): the time of the first one, its severity (relative speed at
// first contact), the number of contact onsets and the total overlap time. A collision does not end the
// episode (the paper's simulator runs through the overlap, its Fig. 11), so ADE is the mean over every step
// of the recording; only a non-finite state ends it early. The simulator never produces NaN.
#pragma once

#include <functional>
#include <random>
#include <string>
#include <vector>

#include "features/car_following_features.h"
#include "models/agent.h"
#include "preprocess/dataset.h"

namespace aida::frenet_sim {

struct FrenetState {
  double s_m = 0, d_m = 0, s_dot_mps = 0, d_dot_mps = 0;
};

struct ReplayEpisode {
  int dataset_episode = 0;
  std::vector<FrenetState> ego, lead;  // recorded, one per 0.1 s step
  double ego_length_m = 4, ego_width_m = 1.8, lead_length_m = 4, lead_width_m = 1.8;
  int num_steps() const { return static_cast<int>(ego.size()); }
};

// The recorded ego and lead of a dataset episode.
ReplayEpisode ReplayEpisodeOf(const preprocess::Episode& episode);

struct SimulatorOptions {
  double step_s = 0.1;
  double lateral_position_gain = 0.01;  // k_d, 1/s^2
  double lateral_velocity_gain = 0.2;   // k_ddot, 1/s
};

enum class EndReason { kCompleted, kNonFiniteState };
const char* EndReasonName(EndReason r);

struct OnlineResult {
  int dataset_episode = 0;
  EndReason end = EndReason::kCompleted;
  int steps = 0;                       // simulated states compared with the recording (incl. the initial one)
  double ade_m = 0;                    // mean Euclidean (s, d) deviation from the recorded ego
  std::vector<double> deviation_m;     // per step
  double min_gap_m = 0;                // minimum bumper gap over the simulated steps
  bool collision = false;              // any overlap of the two boxes
  double first_collision_s = -1;       // time of the first overlap since the start, -1 when none
  double contact_rel_speed_mps = 0;    // dv = s_dot_lead - s_dot_ego at the first overlap (negative: closing), 0 when none
  int num_contacts = 0;                // overlap onsets (a step overlapping after one that did not)
  double overlap_s = 0;                // total time the boxes overlap
  std::vector<FrenetState> ego;        // simulated ego states
};

// True when the oriented boxes of ego and lead overlap in the Frenet plane.
bool BoxesOverlap(const FrenetState& ego, double ego_length_m, double ego_width_m, const FrenetState& lead,
                  double lead_length_m, double lead_width_m);

// What the ego's agent observes: the features preprocessing computes, from the ego and lead states.
features::CarFollowingObservation ObserveAt(const FrenetState& ego, const FrenetState& lead, const ReplayEpisode& episode);

// One constant-acceleration step (see the header comment), the ego never reversing.
FrenetState StepEgo(const FrenetState& x, double accel_s_mps2, const SimulatorOptions& o);

// Called after the agent acted at step t: what it observed, the agent (for its belief and action
// distribution) and the longitudinal acceleration it commanded.
using StepObserver = std::function<void(int step, const features::CarFollowingObservation& observation,
                                        const models::DriverAgent& agent, double accel_mps2)>;

// Runs `agent` (Reset first) on `episode`. Deterministic for a given rng state. `observer` (optional) sees
// every step; it must not change the agent.
OnlineResult Simulate(models::DriverAgent& agent, const ReplayEpisode& episode, std::mt19937_64& rng,
                      const SimulatorOptions& options = {}, const StepObserver* observer = nullptr);

}  // namespace aida::frenet_sim
