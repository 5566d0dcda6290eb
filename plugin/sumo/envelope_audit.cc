#include "sumo/envelope_audit.h"

#include <algorithm>
#include <limits>

namespace aida::sumo {

EnvelopeAudit::EnvelopeAudit(double margin_m, double step_s, bool assume_emergency)
    : envelope_(margin_m, step_s), assume_emergency_(assume_emergency) {}

void EnvelopeAudit::Before(const Traffic& traffic, const std::function<bool(const std::string&)>& controlled) {
  pending_.clear();
  for (const std::string& id : traffic.VehicleIds()) {
    const std::optional<double> speed = traffic.Speed(id);
    if (!speed) continue;
    Pending p{id, controlled(id), std::numeric_limits<double>::infinity()};
    const VehicleLimits limits = traffic.Limits(id);
    EnvelopeVehicle vehicle;
    vehicle.emergency_decel_mps2 = std::max(limits.decel_mps2, limits.emergency_decel_mps2);
    vehicle.decel_mps2 = assume_emergency_ ? vehicle.emergency_decel_mps2 : limits.decel_mps2;
    const LeaderReading leader = traffic.Leader(id, envelope_.LookaheadDistance(vehicle, *speed, limits.accel_mps2), limits.min_gap_m);
    if (!leader.id.empty()) {
      EnvelopeReading r{*speed, leader.gap_m, 0.0, vehicle.decel_mps2, leader.merge_point_m};
      if (!leader.stop_line) {
        r.leader_speed_mps = traffic.Speed(leader.id).value_or(0.0);
        r.leader_decel_mps2 = traffic.Decel(leader.id);
      }
      p.safe_speed_mps = envelope_.SafeSpeed(vehicle, r);
    }
    pending_.push_back(std::move(p));
  }
}

void EnvelopeAudit::After(const Traffic& traffic) {
  for (const Pending& p : pending_) {
    const std::optional<double> speed = traffic.Speed(p.id);
    if (!speed) continue;  // left the network in the step
    EnvelopeTally& tally = p.controlled ? controlled_ : sumo_;
    ++tally.vehicle_steps;
    tally.above += *speed > p.safe_speed_mps;
  }
  pending_.clear();
}

}  // namespace aida::sumo
