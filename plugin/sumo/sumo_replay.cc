#include "sumo/sumo_replay.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "sumo/agent_controller.h"
#include "sumo/straight_network.h"
#include "sumo/sumo_session.h"

namespace aida::sumo {
namespace {

constexpr double kStartMargin_m = 20;  // the ego's rear bumper starts this far into its road

// Episode k: the shift from recorded s to SUMO lane position of the vehicle centre.
double ShiftOf(const frenet_sim::ReplayEpisode& e) { return kStartMargin_m - (e.ego.front().s_m - 0.5 * e.ego_length_m); }

std::string VType(const std::string& id, double length_m, double width_m) {
  return fmt::format(
      "  <vType id=\"{}\" length=\"{:.4f}\" width=\"{:.4f}\" minGap=\"2.5\" maxSpeed=\"60\" accel=\"9\" decel=\"9\" "
      "emergencyDecel=\"9\" sigma=\"0\" speedDev=\"0\"/>\n",
      id, length_m, width_m);
}

std::string Vehicle(const std::string& id, int road, double front_m, double speed_mps) {
  return fmt::format(
      "  <vehicle id=\"{0}\" type=\"{0}\" route=\"r{1}\" depart=\"0\" departLane=\"0\" departPos=\"{2:.6f}\" "
      "departSpeed=\"{3:.6f}\" insertionChecks=\"none\"/>\n",
      id, road, front_m, std::max(0.0, speed_mps));
}

}  // namespace

std::vector<SumoReplayResult> ReplayInSumo(const std::vector<frenet_sim::ReplayEpisode>& episodes, const std::string& model,
                                           const SumoReplayOptions& options) {
  std::vector<SumoReplayResult> results(episodes.size());
  if (episodes.empty()) return results;
  const double dt = 0.1;
  double length_m = 0;
  for (const auto& e : episodes) {
    if (e.num_steps() < 2) throw InputError({"replay", 0, "episode " + std::to_string(e.dataset_episode)}, "needs at least two steps");
    for (const auto& lead : e.lead) length_m = std::max(length_m, lead.s_m + ShiftOf(e) + e.lead_length_m);
  }
  const std::filesystem::path net = BuildStraightNetwork(
      options.work_dir, {static_cast<int>(episodes.size()), 1, length_m + 200, 60.0, 20.0});
  std::string routes = "<routes>\n";
  ControllerOptions controller_options;
  controller_options.seed = options.seed;
  controller_options.speed_mode = options.speed_mode;
  for (std::size_t k = 0; k < episodes.size(); ++k) {
    const auto& e = episodes[k];
    routes += VType(fmt::format("lead{}", k), e.lead_length_m, e.lead_width_m) + VType(fmt::format("ego{}", k), e.ego_length_m, e.ego_width_m);
    routes += fmt::format("  <route id=\"r{0}\" edges=\"road{0}\"/>\n", k);
    controller_options.model_by_type[fmt::format("ego{}", k)] = model;
  }
  for (std::size_t k = 0; k < episodes.size(); ++k) {
    const auto& e = episodes[k];
    const double shift = ShiftOf(e);
    routes += Vehicle(fmt::format("lead{}", k), static_cast<int>(k), e.lead[0].s_m + shift + 0.5 * e.lead_length_m, e.lead[0].s_dot_mps);
    routes += Vehicle(fmt::format("ego{}", k), static_cast<int>(k), e.ego[0].s_m + shift + 0.5 * e.ego_length_m, e.ego[0].s_dot_mps);
  }
  routes += "</routes>\n";
  const std::filesystem::path route_file = options.work_dir / "replay.rou.xml";
  WriteFileAtomically(route_file, [&](std::ostream& os) { os << routes; });

  std::vector<std::string> args = PinnedSumoOptions(static_cast<int>(options.seed));
  args.insert(args.end(), {"-n", net.string(), "-r", route_file.string()});
  if (options.gui && options.gui_delay_ms > 0) args.insert(args.end(), {"--delay", std::to_string(options.gui_delay_ms)});
  SumoSession session(args, options.gui);
  session.Step();  // insertion: every vehicle now stands at its recorded step-0 state
  AgentController controller(session.traffic(), controller_options);
  std::vector<bool> running(episodes.size(), true);
  std::vector<std::string> lead_ids(episodes.size()), ego_ids(episodes.size());
  int max_steps = 0;
  for (std::size_t k = 0; k < episodes.size(); ++k) {
    lead_ids[k] = fmt::format("lead{}", k);
    ego_ids[k] = fmt::format("ego{}", k);
    results[k].dataset_episode = episodes[k].dataset_episode;
    results[k].min_gap_m = std::numeric_limits<double>::infinity();
    max_steps = std::max(max_steps, episodes[k].num_steps());
  }
  // Compares step t of episode k with its recording; returns false when the episode ends here.
  const auto record = [&](std::size_t k, int t) {
    const auto& e = episodes[k];
    SumoReplayResult& r = results[k];
    const double shift = ShiftOf(e);
    const double ego_front_m = session.LanePosition(ego_ids[k]);
    const double lead_front_m = session.LanePosition(lead_ids[k]);
    const double ego_s_m = ego_front_m - 0.5 * e.ego_length_m - shift, lead_s_m = lead_front_m - 0.5 * e.lead_length_m - shift;
    r.deviation_m.push_back(std::abs(ego_s_m - e.ego[t].s_m));
    r.lead_max_error_m = std::max(r.lead_max_error_m, std::abs(lead_s_m - e.lead[t].s_m));
    r.min_gap_m = std::min(r.min_gap_m, lead_front_m - e.lead_length_m - ego_front_m);
    r.steps = t + 1;
    return t + 1 < e.num_steps() && !r.collision;
  };
  for (std::size_t k = 0; k < episodes.size(); ++k) record(k, 0);
  for (int t = 0; t + 1 < max_steps; ++t) {
    ThrowIfInterrupted();
    for (std::size_t k = 0; k < episodes.size(); ++k) {
      if (!running[k]) continue;
      // The lead moves exactly to its next recorded position (SUMO's Euler update: x' = x + v' dt).
      const auto& lead = episodes[k].lead;
      session.traffic().SetModes(lead_ids[k], 0, -1);
      session.traffic().SetSpeed(lead_ids[k], std::max(0.0, (lead[t + 1].s_m - lead[t].s_m) / dt));
    }
    controller.Step();
    for (const CollisionReading& c : controller.last_changes().collisions) {
      for (std::size_t k = 0; k < episodes.size(); ++k) {
        if (running[k] && !results[k].collision && (c.collider == ego_ids[k] || c.victim == ego_ids[k])) {
          results[k].collision = true;
          results[k].first_collision_s = (t + 1) * dt;
        }
      }
    }
    for (std::size_t k = 0; k < episodes.size(); ++k) {
      if (!running[k]) continue;
      if (!record(k, t + 1)) {
        running[k] = false;
        session.Remove(ego_ids[k]);
        session.Remove(lead_ids[k]);
      }
    }
  }
  for (SumoReplayResult& r : results) {
    double sum = 0;
    for (double d : r.deviation_m) sum += d;
    r.ade_m = sum / static_cast<double>(std::max<std::size_t>(1, r.deviation_m.size()));
  }
  return results;
}

}  // namespace aida::sumo
