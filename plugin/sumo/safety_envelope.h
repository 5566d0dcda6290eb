// A minimal-intervention safety envelope between a driver model and SUMO (`aida-sumo run --safety
// envelope`): the model's speed command passes unchanged unless it would leave the follower unable to stop
// behind its leader; then the least braking that restores that condition is applied instead. No libsumo:
// the controller passes this step's readings.
//
// Safe-following condition (Gipps 1981, as in Krauss' safe speed), for SUMO's Euler step (speeds change at
// the start of the step, positions move with the new speed): with v' the follower's next speed and the
// leader braking at b_l during this step, v_l' = max(0, v_l - b_l dt), the gap after the step is
// g' = g + (v_l' - v') dt, and from then on both brake, the follower at its decel b_f, the leader at b_l.
// b_l is the leader's vType decel but at least b_f: a leader that brakes more gently than the follower stops
// later, and then the gap is smallest before the stops, where a condition on the stopped positions does not
// look (with b_l >= b_f it is smallest at the end, or now).
// The follower stops behind the leader when
//   g' - margin >= v'^2 / (2 b_f) - D_l,   D_l = max(0, v_l'^2 / (2 b_l) - v_l' dt / 2)
// (D_l is the leader's Euler stopping distance, which is shorter than the continuous one by v_l' dt / 2;
// the follower's continuous distance is longer than its Euler one, so both err on the safe side). It holds
// for every v' up to the positive root of v'^2 / (2 b_f) + v' dt - C = 0, C = g - margin + v_l' dt + D_l:
//   v'_safe = b_f (sqrt(dt^2 + 2 C / b_f) - dt)   (0 when C <= 0).
// A command above v'_safe is replaced by max(v'_safe, v - b_emergency dt, 0): the least braking that
// restores the condition, or the hardest braking the vehicle can do when none can.
//
// A leader side by side before a merge (in merge order, gap < 0: the follower's front is ahead of its rear)
// is not behind the follower's stopping point, whatever the leader's speed: until it is behind, the
// follower must be able to stop before the merge point, the condition above with a standing leader at the
// merge point (g = the follower's distance to it, v_l = 0). Measured on the merging scenario (BC-MLP,
// seed 1, t = 562-565.5): a car with the right of way ran alongside a committed merger 3 m ahead, 0.45 m/s
// faster, at a merged gap of -1.7 m; Gipps' condition credited the merger's stopping distance, so the
// envelope let the car brake at 0.6 m/s^2 into the merge, where they touched.
#pragma once

#include <limits>

namespace aida::sumo {

struct EnvelopeVehicle {
  double decel_mps2 = 4.5;            // b_f: the braking the condition assumes the follower can do (vType decel)
  double emergency_decel_mps2 = 9.0;  // the hardest braking an intervention may apply (vType emergencyDecel)
};

struct EnvelopeReading {
  double speed_mps = 0;          // v, the follower now
  double gap_m = 0;              // g, bumper to bumper (may be <= 0 in a contact)
  double leader_speed_mps = 0;   // v_l
  double leader_decel_mps2 = 4.5;  // b_l (the leader's vType decel, SUMO's own assumption about it)
  double merge_point_m = std::numeric_limits<double>::quiet_NaN();  // a leader in merge order: distance to the merge point
};

struct EnvelopeDecision {
  double speed_mps = 0;      // the speed to command for the end of the step
  bool intervened = false;   // the model's command was replaced
  double safe_speed_mps = 0; // v'_safe
};

class SafetyEnvelope {
 public:
  // margin_m: bumper gap kept at a standstill behind a stopped leader; step_s: SUMO's step.
  SafetyEnvelope(double margin_m, double step_s);

  // The largest next speed that keeps the condition (v'_safe above).
  double SafeSpeed(const EnvelopeVehicle& vehicle, const EnvelopeReading& r) const;
  // The model's command `commanded_speed_mps` (for the end of this step) through the envelope.
  EnvelopeDecision Filter(const EnvelopeVehicle& vehicle, const EnvelopeReading& r, double commanded_speed_mps) const;
  // How far ahead a leader can matter for a follower at `speed_mps`: the gap at which v'_safe >= v + a dt
  // for any leader, i.e. the follower's stopping distance from its fastest next speed, plus the margin.
  double LookaheadDistance(const EnvelopeVehicle& vehicle, double speed_mps, double max_accel_mps2) const;

  double margin_m() const { return margin_m_; }

 private:
  double margin_m_, step_s_;
};

}  // namespace aida::sumo
