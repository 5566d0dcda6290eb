// How often the safety envelope's condition would overrule each driver's own speed, model-driven or SUMO's:
// the reference for the envelope's intervention rate. A rate of interventions on the model cars means little
// alone; beside it, the share of steps on which the same condition (safety_envelope.h, with the same margin
// and braking assumption) would have replaced the speeds SUMO's own drivers chose says how much of it is the
// condition's strictness and how much the model.
//
// Sampled (e.g. at 1 Hz): Before(), on a step's state before the drivers act, reads every vehicle's leader
// (as the controller does, as far as the envelope's lookahead) and keeps its safe next speed v'_safe; After(),
// after the step, compares each vehicle's realised speed v' with it. A vehicle with no leader in range is
// checked and within the condition (the envelope has nothing to filter), as an agent-step without a leader
// is in the intervention rate's denominator. Vehicles that left in the step are not counted.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "sumo/safety_envelope.h"
#include "sumo/traffic.h"

namespace aida::sumo {

struct EnvelopeTally {
  long vehicle_steps = 0;  // checked
  long above = 0;          // realised speed above v'_safe: the envelope would have replaced it
  double share() const { return vehicle_steps > 0 ? static_cast<double>(above) / static_cast<double>(vehicle_steps) : 0.0; }
};

class EnvelopeAudit {
 public:
  // `assume_emergency`: the condition takes each vehicle's emergencyDecel as its braking (--envelope-braking
  // emergency), else its vType decel.
  EnvelopeAudit(double margin_m, double step_s, bool assume_emergency);

  // `controlled(id)`: whether the vehicle is model-driven (tallied apart from SUMO's drivers).
  void Before(const Traffic& traffic, const std::function<bool(const std::string&)>& controlled);
  void After(const Traffic& traffic);

  const EnvelopeTally& controlled() const { return controlled_; }
  const EnvelopeTally& sumo() const { return sumo_; }

 private:
  struct Pending {
    std::string id;
    bool controlled = false;
    double safe_speed_mps = 0;
  };
  SafetyEnvelope envelope_;
  bool assume_emergency_;
  std::vector<Pending> pending_;
  EnvelopeTally controlled_, sumo_;
};

}  // namespace aida::sumo
