#include "sumo/safety_envelope.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace aida::sumo {

SafetyEnvelope::SafetyEnvelope(double margin_m, double step_s) : margin_m_(margin_m), step_s_(step_s) {
  if (!(margin_m >= 0 && std::isfinite(margin_m))) {
    throw InputError({"command line", 0, "--envelope-margin"}, "must be a finite gap >= 0 m, got " + std::to_string(margin_m));
  }
  if (!(step_s > 0 && std::isfinite(step_s))) throw InputError({"SUMO", 0, "step-length"}, "the envelope needs a positive step");
}

double SafetyEnvelope::SafeSpeed(const EnvelopeVehicle& vehicle, const EnvelopeReading& r) const {
  if (r.gap_m < 0 && std::isfinite(r.merge_point_m)) return SafeSpeed(vehicle, {r.speed_mps, r.merge_point_m, 0.0, r.leader_decel_mps2});
  const double dt = step_s_;
  const double b_f = vehicle.decel_mps2, b_l = std::max(r.leader_decel_mps2, b_f);
  const double v_l_next = std::max(0.0, r.leader_speed_mps - b_l * dt);
  const double leader_stop_m = std::max(0.0, v_l_next * v_l_next / (2 * b_l) - v_l_next * dt / 2);
  const double c = r.gap_m - margin_m_ + v_l_next * dt + leader_stop_m;
  if (c <= 0) return 0;
  return b_f * (std::sqrt(dt * dt + 2 * c / b_f) - dt);
}

EnvelopeDecision SafetyEnvelope::Filter(const EnvelopeVehicle& vehicle, const EnvelopeReading& r, double commanded_speed_mps) const {
  EnvelopeDecision d;
  d.safe_speed_mps = SafeSpeed(vehicle, r);
  d.speed_mps = commanded_speed_mps;
  if (commanded_speed_mps <= d.safe_speed_mps) return d;
  d.intervened = true;
  const double hardest_mps = std::max(0.0, r.speed_mps - vehicle.emergency_decel_mps2 * step_s_);
  d.speed_mps = std::max(d.safe_speed_mps, hardest_mps);
  return d;
}

double SafetyEnvelope::LookaheadDistance(const EnvelopeVehicle& vehicle, double speed_mps, double max_accel_mps2) const {
  // With a leader standing still, C = g - margin; v'_safe >= v_max exactly when C >= v_max^2 / (2 b_f) + v_max dt.
  const double v_max = speed_mps + std::max(0.0, max_accel_mps2) * step_s_;
  return v_max * v_max / (2 * vehicle.decel_mps2) + v_max * step_s_ + margin_m_;
}

}  // namespace aida::sumo
