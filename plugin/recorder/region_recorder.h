// Records vehicles inside a drone-sized region at every step, in the INTERACTION track layout.
//
// Track ids start at 1 per recording; a vehicle that leaves the region and comes back gets a new id.
// Rows carry box centres (SUMO's front-bumper positions moved back by half a length), velocity
// components along the heading, the heading psi_rad (east = 0, counter-clockwise), length and width.
// Optional tracking noise imitates video or drone tracking (seeded): per track and axis a stationary AR(1)
// process of sd sd_m and correlation time correlation_s added to the positions,
//   n_k = rho n_{k-1} + sd sqrt(1 - rho^2) eps_k,  rho = exp(-0.1 s / correlation_s)  (0: white),
// n_0 ~ N(0, sd^2); a noisy track's velocity components are then the central differences of its noisy
// positions (what a tracker reports; one-sided at the ends), its heading stays the box orientation.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "interaction/interaction_writer.h"
#include "recorder/lanelet_export.h"
#include "recorder/scenario_spec.h"
#include "sumo/sumo_session.h"

namespace aida::recorder {

// Which SUMO vehicle a track of one recording is, and when it was seen.
struct TrackIdentity {
  int track_id = 0;
  std::string sumo_id, type_id;
  int first_frame = 0, last_frame = 0;
};

class RegionRecorder {
 public:
  RegionRecorder(RegionBox box, TrackingNoise noise, std::uint64_t seed);

  // agent_type written for each SUMO vType id (default "car").
  void SetAgentTypes(std::map<std::string, std::string> agent_type_of_vtype) { agent_types_ = std::move(agent_type_of_vtype); }

  // Starts a new recording: frames count from 1, track ids from 1.
  void BeginRecording();
  // Adds one frame (the snapshot after a simulation step) to the current recording.
  void AddFrame(const std::vector<sumo::VehicleSnapshot>& vehicles);

  // Rows of the current recording sorted by (track_id, frame_id), and the identity of each track.
  std::vector<interaction::TrackRow> Rows() const;
  const std::vector<TrackIdentity>& tracks() const { return tracks_; }
  int num_frames() const { return frame_; }

 private:
  RegionBox box_;
  TrackingNoise noise_;
  double rho_ = 0;  // AR(1) coefficient per 0.1 s frame
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  int frame_ = 0;
  std::map<std::string, int> open_track_;  // SUMO id -> index into tracks_ while inside the region
  std::vector<TrackIdentity> tracks_;
  std::vector<std::vector<interaction::TrackRow>> rows_;  // per track
  std::vector<std::array<double, 2>> noise_state_m_;      // per track: the AR(1) state of x and y
  std::map<std::string, std::string> agent_types_;
};

}  // namespace aida::recorder
