// The Intelligent Driver Model (Treiber et al. 2000; paper Eqs. (idm1), (idm2)), templated on the scalar
// so Ceres can differentiate it:
//   a = a_max [1 - (v / v0)^4 - (s* / d)^2],   s* = d0 + v tau - v dv / (2 sqrt(a_max b))
// with v the ego speed, d the bumper gap and dv = v_lead - v (positive when the gap opens).
#pragma once

#include <cmath>

namespace aida::models {

struct IdmParameters {
  double desired_speed_mps = 12.0;    // v0 (paper's fit: 12.2)
  double time_headway_s = 1.0;        // tau (0.83)
  double min_gap_m = 2.0;             // d0 (1.07)
  double max_accel_mps2 = 1.0;        // a_max (0.21)
  double comfort_decel_mps2 = 1.5;    // b (2.68)
};

// Desired gap s* (may be below d0 when the lead pulls away, as in the paper's rule).
template <typename T>
T IdmDesiredGap(const T& speed_mps, const T& rel_speed_mps, const T& tau, const T& d0, const T& a_max, const T& b) {
  using std::sqrt;
  return d0 + speed_mps * tau - speed_mps * rel_speed_mps / (T(2) * sqrt(a_max * b));
}

// IDM acceleration. Preconditions: gap_m > 0, all parameters > 0 (gap_m <= 0 gives an unbounded brake).
template <typename T>
T IdmAcceleration(const T& speed_mps, const T& gap_m, const T& rel_speed_mps, const T& v0, const T& tau,
                  const T& d0, const T& a_max, const T& b) {
  const T ratio = speed_mps / v0;
  const T ratio2 = ratio * ratio;
  const T gap_ratio = IdmDesiredGap(speed_mps, rel_speed_mps, tau, d0, a_max, b) / gap_m;
  return a_max * (T(1) - ratio2 * ratio2 - gap_ratio * gap_ratio);
}

// The acceleration a model realises over a step of step_s: a car does not reverse, so a brake that would
// take the speed below zero within the step stops it instead, max(a, -v / step). For a car at rest behind
// its lead the rule asks for a < 0 whenever d < d0, but the car stays at rest; scoring the rule's a against
// the recorded 0 biases a one-step fit (measured on a one-IDM SUMO recording: d0 16 % low, tau 9 % high).
template <typename T>
T RealisedAcceleration(const T& accel_mps2, const T& speed_mps, double step_s) {
  const T floor = -speed_mps / step_s;
  return accel_mps2 < floor ? floor : accel_mps2;
}

// IDM's free-road term, a = a_max [1 - (v / v0)^4]: the acceleration with no leader.
inline double IdmFreeRoadAcceleration(double speed_mps, double v0_mps, double a_max_mps2) {
  const double ratio2 = (speed_mps / v0_mps) * (speed_mps / v0_mps);
  return a_max_mps2 * (1 - ratio2 * ratio2);
}

inline double IdmAcceleration(const IdmParameters& p, double speed_mps, double gap_m, double rel_speed_mps) {
  return IdmAcceleration(speed_mps, gap_m, rel_speed_mps, p.desired_speed_mps, p.time_headway_s, p.min_gap_m,
                         p.max_accel_mps2, p.comfort_decel_mps2);
}

}  // namespace aida::models
