// The monitor's side of AIDA-SUMO's DDS topics: readers for agent steps, model and run metadata and
// events (QoS matching the publisher's, DESIGN.md sec. 7), per-vehicle loss accounting from the sequence
// numbers, and reports of incompatible QoS.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace aida::monitor {

struct StepSample {
  std::string vehicle;
  std::int64_t sim_time_ms = 0;
  std::uint64_t sequence_number = 0;
  std::uint32_t model_id = 0;
  float gap_m = 0, rel_speed_mps = 0, tau_inv_per_s = 0, speed_mps = 0;
  std::vector<float> belief, action_probabilities;
  int action = -1;
  float commanded_accel_mps2 = 0, realised_accel_mps2 = 0;
  bool free_road_law = false, envelope_intervened = false;  // who drove the step besides the model
};

struct ModelInfo {
  std::uint32_t model_id = 0;
  std::string model_file, model_type;
  std::uint32_t num_states = 0, num_actions = 0;
  std::vector<float> action_means_mps2;
  std::vector<std::string> feature_names;
};

struct RunInfo {
  std::string run_id, scenario, code_version;
  std::uint64_t seed = 0;
  double step_s = 0;
  bool running = false;
};

struct EventSample {
  std::string vehicle, kind, other, detail;
  std::int64_t sim_time_ms = 0;
};

struct VehicleStats {
  std::uint64_t received = 0, lost = 0;  // lost: gaps in the sequence numbers
  std::int64_t last_sequence = -1;
};

// Loss by sequence number (per vehicle, 0 on its first published step, +1 per step). Gaps between received
// samples are lost; so are the samples before a vehicle's first received one when the vehicle appeared
// while the monitor was already receiving (its first sample is later than the monitor's first): it was
// born under observation, so its sequence numbers 0.. were published to us. Vehicles already driving when
// the monitor joined count from their first received sample.
class SequenceLoss {
 public:
  void Observe(VehicleStats& stats, std::int64_t sequence, std::int64_t sim_time_ms) {
    if (first_sim_time_ms_ < 0) first_sim_time_ms_ = sim_time_ms;
    if (stats.last_sequence < 0) {
      if (sim_time_ms > first_sim_time_ms_) stats.lost += static_cast<std::uint64_t>(sequence);
    } else if (sequence > stats.last_sequence + 1) {
      stats.lost += static_cast<std::uint64_t>(sequence - stats.last_sequence - 1);
    }
    stats.last_sequence = std::max(stats.last_sequence, sequence);
    ++stats.received;
  }

 private:
  std::int64_t first_sim_time_ms_ = -1;
};

class Subscriber {
 public:
  // `reliable_steps` requests reliable delivery on the step topic, which the best-effort publisher cannot
  // offer: the mismatch is reported through incompatible_qos(), as for any other mismatch.
  Subscriber(int domain, bool reliable_steps);
  ~Subscriber();
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  // Takes what arrived (waits up to `timeout_ms` for anything); calls the handlers; returns the samples.
  int Poll(int timeout_ms);

  std::function<void(const StepSample&)> on_step;
  std::function<void(const ModelInfo&)> on_model;
  std::function<void(const RunInfo&)> on_run;
  std::function<void(const EventSample&)> on_event;

  const std::map<std::string, VehicleStats>& vehicles() const { return vehicles_; }
  // Human-readable reports of incompatible QoS (topic and policy), accumulated.
  std::vector<std::string> incompatible_qos() const;

 private:
  int participant_ = 0, waitset_ = 0;
  int step_reader_ = 0, model_reader_ = 0, run_reader_ = 0, event_reader_ = 0;
  std::map<std::string, VehicleStats> vehicles_;
  SequenceLoss loss_;
  StepSample step_;  // reused for every step sample: its vectors keep their capacity
};

}  // namespace aida::monitor
