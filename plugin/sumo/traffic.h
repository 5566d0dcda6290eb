// What the agent controller needs from a running microscopic traffic simulation, and nothing more: this
// step's readings of a vehicle (speed, leader and bumper gap, vType limits), speed commands, and what the
// last step changed (departures, arrivals, teleports, collisions). The controller is written against this
// interface only, so it is tested without SUMO (tests/plugin/sumo/controller_core_test.cc drives it on a
// scripted road); LibsumoTraffic (sumo_session.h) is the implementation on an in-process SUMO, and the one
// place that converts SUMO's errors.
//
// Contract of every implementation: a call about a vehicle that does not exist throws InputError naming the
// vehicle and the call, except Speed, which reports it (the controller releases vanished vehicles).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace aida::sumo {

// A vehicle's type and the limits its vType gives, read once when the controller attaches it.
struct VehicleLimits {
  std::string type_id, vehicle_class;
  double min_gap_m = 0;             // SUMO's minGap: the standstill gap its own models keep
  double accel_mps2 = 0;            // vType accel
  double decel_mps2 = 0;            // vType decel (comfortable braking)
  double emergency_decel_mps2 = 0;  // vType emergencyDecel (the physical limit)
  double tau_s = 1;                 // vType tau: the time headway SUMO's own models keep
};

struct LeaderReading {
  std::string id;    // empty when there is none within the range asked for
  double gap_m = 0;  // bumper to bumper (for SUMO: getLeader's gap plus the ego's minGap, which it excludes)
  // The vehicle must stop `gap_m` ahead, at a stop line, to let `id` pass first: the leader is that line,
  // standing (speed 0), not the vehicle `id`.
  bool stop_line = false;
  // A leader in merge order (a car on another lane into the same merge that gets there first; `gap_m` is
  // the gap they will have once merged): the vehicle's distance to the merge point. NaN for any other.
  double merge_point_m = std::numeric_limits<double>::quiet_NaN();
};

// A car in merge order that has not yet fallen behind: its merged gap is negative.
inline bool InMergeOrderAlongside(const LeaderReading& r) { return r.gap_m < 0 && std::isfinite(r.merge_point_m); }

// A reading as it binds the car. A car in merge order still alongside (a negative merged gap) binds at the
// merge point, as a standing car there, as the envelope takes it (safety_envelope.h): compared by its
// negative gap it would look the most binding of all and hide a car just ahead on the lane, and no model has
// seen a negative gap. A stop line stands too; any other reading binds as it is, at its leader's speed.
inline bool BindsStanding(const LeaderReading& r) { return r.stop_line || InMergeOrderAlongside(r); }
inline double BindingGap(const LeaderReading& r) { return InMergeOrderAlongside(r) ? std::max(0.0, r.merge_point_m) : r.gap_m; }

// How strongly a leader reading binds: the highest speed, squared, from which the car could still stop
// behind it braking at `decel_mps2`, v^2 = v_leader^2 + 2 decel gap, at its BindingGap (v_leader = 0 when it
// BindsStanding; `leader_speed_mps` is then not read). Of several readings the one with the lowest value binds.
inline double BindingSpeedSquared(const LeaderReading& r, double leader_speed_mps, double decel_mps2) {
  const double v_mps = BindsStanding(r) ? 0.0 : leader_speed_mps;
  return v_mps * v_mps + 2.0 * decel_mps2 * BindingGap(r);
}

struct CollisionReading {
  std::string collider, victim, type;
};

// What one simulation step changed, in the simulator's order.
struct StepChanges {
  std::vector<std::string> arrived, starting_teleport, ending_teleport, departed;
  std::vector<CollisionReading> collisions;  // every contact present after the step
  void clear() {
    arrived.clear();
    starting_teleport.clear();
    ending_teleport.clear();
    departed.clear();
    collisions.clear();
  }
};

class Traffic {
 public:
  virtual ~Traffic() = default;

  virtual double time_s() const = 0;
  virtual double step_length_s() const = 0;

  // vTypes: ids and a generic parameter (empty when not set).
  virtual std::vector<std::string> TypeIds() const = 0;
  virtual std::string TypeParameter(const std::string& type_id, const std::string& key) const = 0;

  // Vehicles in the network now.
  virtual std::vector<std::string> VehicleIds() const = 0;
  virtual std::string TypeOf(const std::string& vehicle) const = 0;
  virtual VehicleLimits Limits(const std::string& vehicle) const = 0;
  // The speed, or nothing when the vehicle no longer exists (removed behind the controller's back).
  virtual std::optional<double> Speed(const std::string& vehicle) const = 0;
  // The nearest vehicle ahead within `range_m` (bumper gap), or none: on the route's lanes, and also (as the
  // simulator's own drivers see them) on a lane a lane change is moving the vehicle onto, and ahead in the
  // merge order at a merge the vehicle's lane yields at, or that merge's stop line while a car with the right
  // of way is due there first (see LibsumoTraffic::Leader).
  virtual LeaderReading Leader(const std::string& vehicle, double range_m) const = 0;
  // The same for a caller that knows the vehicle's minGap (VehicleLimits::min_gap_m): an implementation that
  // converts the simulator's gap with it need not look it up.
  virtual LeaderReading Leader(const std::string& vehicle, double range_m, double /*min_gap_m*/) const { return Leader(vehicle, range_m); }
  virtual double Width(const std::string& vehicle) const = 0;
  virtual double Decel(const std::string& vehicle) const = 0;
  // The speed the vehicle drives at on a free road here: its lane's limit times its speed factor, at most
  // its vType's maxSpeed (SUMO's getAllowedSpeed).
  virtual double DesiredSpeed(const std::string& vehicle) const = 0;

  // SUMO's speed mode (0: the command alone; 31: SUMO's safe speed kept) and lane-change mode (< 0:
  // the simulator's default).
  virtual void SetModes(const std::string& vehicle, int speed_mode, int lane_change_mode) = 0;
  // The speed the vehicle reaches at the end of the next step (SUMO's setSpeed with Euler integration).
  virtual void SetSpeed(const std::string& vehicle, double speed_mps) = 0;

  // Advances one step.
  virtual void Advance() = 0;
  // What the last step changed, into `out` (cleared first; capacity reused).
  virtual void ReadChanges(StepChanges& out) const = 0;
};

}  // namespace aida::sumo
