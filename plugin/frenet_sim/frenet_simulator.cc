#include "frenet_sim/frenet_simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/polygon.h"

namespace aida::frenet_sim {

using preprocess::Column;

ReplayEpisode ReplayEpisodeOf(const preprocess::Episode& episode) {
  ReplayEpisode r;
  r.dataset_episode = episode.id;
  r.ego_length_m = episode.ego_length_m;
  r.ego_width_m = episode.ego_width_m;
  r.lead_length_m = episode.lead_length_m;
  r.lead_width_m = episode.lead_width_m;
  for (int t = 0; t < episode.num_steps(); ++t) {
    const auto row = episode.steps.row(t);
    r.ego.push_back({row[Column::kEgoS], row[Column::kEgoD], row[Column::kEgoSDot], row[Column::kEgoDDot]});
    r.lead.push_back({row[Column::kLeadS], row[Column::kLeadD], row[Column::kLeadSDot], row[Column::kLeadDDot]});
  }
  return r;
}

const char* EndReasonName(EndReason r) {
  switch (r) {
    case EndReason::kCompleted: return "completed";
    case EndReason::kNonFiniteState: return "non_finite_state";
  }
  return "unknown";
}

namespace {

std::array<geometry::Point, 4> BoxOf(const FrenetState& x, double length_m, double width_m) {
  const double heading = (x.s_dot_mps == 0 && x.d_dot_mps == 0) ? 0.0 : std::atan2(x.d_dot_mps, x.s_dot_mps);
  return geometry::OrientedBoxCorners(geometry::Point(x.s_m, x.d_m), heading, length_m, width_m);
}

bool Finite(const FrenetState& x) {
  return std::isfinite(x.s_m) && std::isfinite(x.d_m) && std::isfinite(x.s_dot_mps) && std::isfinite(x.d_dot_mps);
}

}  // namespace

bool BoxesOverlap(const FrenetState& ego, double ego_length_m, double ego_width_m, const FrenetState& lead,
                  double lead_length_m, double lead_width_m) {
  const auto a = BoxOf(ego, ego_length_m, ego_width_m), b = BoxOf(lead, lead_length_m, lead_width_m);
  return geometry::ConvexPolygonsOverlap(a.data(), 4, b.data(), 4);
}

features::CarFollowingObservation ObserveAt(const FrenetState& ego, const FrenetState& lead, const ReplayEpisode& e) {
  return features::ObserveLead(ego.s_m, ego.s_dot_mps, e.ego_length_m, lead.s_m, lead.s_dot_mps, e.lead_length_m, e.lead_width_m);
}

FrenetState StepEgo(const FrenetState& x, double accel_s_mps2, const SimulatorOptions& o) {
  const double dt = o.step_s;
  FrenetState next = x;
  if (x.s_dot_mps + accel_s_mps2 * dt >= 0) {
    next.s_m = x.s_m + x.s_dot_mps * dt + 0.5 * accel_s_mps2 * dt * dt;
    next.s_dot_mps = x.s_dot_mps + accel_s_mps2 * dt;
  } else {
    // Stops within the step: travels v^2 / (2 |a|) and stays (accel_s_mps2 < 0 here).
    next.s_m = x.s_m + x.s_dot_mps * x.s_dot_mps / (-2.0 * accel_s_mps2);
    next.s_dot_mps = 0;
  }
  const double accel_d = -o.lateral_position_gain * x.d_m - o.lateral_velocity_gain * x.d_dot_mps;
  next.d_m = x.d_m + x.d_dot_mps * dt + 0.5 * accel_d * dt * dt;
  next.d_dot_mps = x.d_dot_mps + accel_d * dt;
  return next;
}

OnlineResult Simulate(models::DriverAgent& agent, const ReplayEpisode& e, std::mt19937_64& rng, const SimulatorOptions& o,
                      const StepObserver* observer) {
  OnlineResult r;
  r.dataset_episode = e.dataset_episode;
  r.min_gap_m = std::numeric_limits<double>::infinity();
  agent.Reset();
  const int T = e.num_steps();
  r.deviation_m.reserve(T);
  r.ego.reserve(T);
  FrenetState x = T > 0 ? e.ego[0] : FrenetState{};
  bool overlapping = false;
  for (int t = 0; t < T; ++t) {
    const FrenetState& lead = e.lead[t];
    r.ego.push_back(x);
    r.deviation_m.push_back(std::hypot(x.s_m - e.ego[t].s_m, x.d_m - e.ego[t].d_m));
    r.min_gap_m = std::min(r.min_gap_m, features::BumperGap(lead.s_m, x.s_m, e.lead_length_m, e.ego_length_m));
    r.steps = t + 1;
    const bool overlap = BoxesOverlap(x, e.ego_length_m, e.ego_width_m, lead, e.lead_length_m, e.lead_width_m);
    if (overlap) {
      if (!r.collision) {
        r.collision = true;
        r.first_collision_s = t * o.step_s;
        r.contact_rel_speed_mps = features::RelativeSpeed(lead.s_dot_mps, x.s_dot_mps);
      }
      if (!overlapping) ++r.num_contacts;
      r.overlap_s += o.step_s;
    }
    overlapping = overlap;
    if (t + 1 == T) break;
    const features::CarFollowingObservation observation = ObserveAt(x, lead, e);
    agent.Observe(observation);
    const double accel_mps2 = agent.SampleAcceleration(rng);
    if (observer != nullptr) (*observer)(t, observation, agent, accel_mps2);
    const FrenetState next = StepEgo(x, accel_mps2, o);
    if (!Finite(next)) {
      r.end = EndReason::kNonFiniteState;
      break;
    }
    x = next;
  }
  double sum = 0;
  for (double v : r.deviation_m) sum += v;
  r.ade_m = r.deviation_m.empty() ? 0.0 : sum / static_cast<double>(r.deviation_m.size());
  if (!std::isfinite(r.min_gap_m)) r.min_gap_m = 0;
  return r;
}

}  // namespace aida::frenet_sim
