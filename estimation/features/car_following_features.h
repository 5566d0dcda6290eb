// The car-following observation, computed one way for preprocessing, the Frenet simulator and the SUMO
// bridge (DESIGN.md sec. 2). Templated on the scalar so the same code runs with ceres::Jet.
#pragma once

#include <cmath>

namespace aida::features {

// Beyond this bumper-to-bumper gap there is no car following; in closed loop an agent without a lead
// observes (d, dv, tau_inv) = (kNoLeadGap_m, 0, 0).
inline constexpr double kNoLeadGap_m = 60.0;

// The data's time step (10 Hz, DESIGN.md sec. 2), which the fits and the simulators step with too.
inline constexpr double kStep_s = 0.1;

// Gap d = (s_lead - s_ego) - (L_lead + L_ego) / 2, bumper to bumper along s (positions are centres).
template <typename T>
T BumperGap(const T& s_lead_m, const T& s_ego_m, const T& lead_length_m, const T& ego_length_m) {
  return (s_lead_m - s_ego_m) - T(0.5) * (lead_length_m + ego_length_m);
}

// Relative speed dv = s_dot_lead - s_dot_ego, positive when the lead pulls away.
template <typename T>
T RelativeSpeed(const T& lead_s_dot_mps, const T& ego_s_dot_mps) {
  return lead_s_dot_mps - ego_s_dot_mps;
}

// Inverse time to collision from looming (Lee 1976):
//   theta = 2 atan(W / (2 x)),  theta_dot = W dv / (x^2 + W^2 / 4),  tau_inv = theta_dot / theta,
// with x the gap and W the lead's width. Its sign follows dv (negative when closing). The expression is
// finite as x -> 0+ (theta -> pi), so x <= 0 (boxes touching or overlapping) is evaluated at x = 0:
// tau_inv = 4 dv / (pi W).
template <typename T>
T InverseTimeToCollision(const T& gap_m, const T& rel_speed_mps, const T& lead_width_m) {
  using std::atan2;
  const T x = gap_m > T(0) ? gap_m : T(0);
  const T theta = T(2) * atan2(lead_width_m, T(2) * x);
  const T theta_dot = lead_width_m * rel_speed_mps / (x * x + T(0.25) * lead_width_m * lead_width_m);
  return theta_dot / theta;
}

// The observation of one step: BC and AIDA use (gap, rel_speed, tau_inv); IDM uses (speed, gap, rel_speed).
struct CarFollowingObservation {
  double gap_m = kNoLeadGap_m;    // d
  double rel_speed_mps = 0;       // dv
  double tau_inv_per_s = 0;       // tau^-1
  double speed_mps = 0;           // v = s_dot of the ego
};

// Observation from a bumper gap and the two speeds along the lane (what the SUMO bridge measures).
inline CarFollowingObservation ObserveGap(double gap_m, double ego_s_dot_mps, double lead_s_dot_mps, double lead_width_m) {
  CarFollowingObservation o;
  o.gap_m = gap_m;
  o.rel_speed_mps = RelativeSpeed(lead_s_dot_mps, ego_s_dot_mps);
  o.tau_inv_per_s = InverseTimeToCollision(o.gap_m, o.rel_speed_mps, lead_width_m);
  o.speed_mps = ego_s_dot_mps;
  return o;
}

// Observation from the Frenet states of ego and lead on the ego's lane.
inline CarFollowingObservation ObserveLead(double ego_s_m, double ego_s_dot_mps, double ego_length_m,
                                           double lead_s_m, double lead_s_dot_mps, double lead_length_m,
                                           double lead_width_m) {
  return ObserveGap(BumperGap(lead_s_m, ego_s_m, lead_length_m, ego_length_m), ego_s_dot_mps, lead_s_dot_mps, lead_width_m);
}

// Observation when no lead is within kNoLeadGap_m.
inline CarFollowingObservation ObserveNoLead(double ego_s_dot_mps) {
  CarFollowingObservation o;
  o.speed_mps = ego_s_dot_mps;
  return o;
}

}  // namespace aida::features
