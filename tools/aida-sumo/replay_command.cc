// `aida-sumo replay`: the closed-loop evaluation inside SUMO. A seeded choice of test episodes per lane
// group (the same choice as `aida evaluate online` for the same seed) is replayed on SUMO test tracks: the
// lead follows its recording, the ego is driven by each model. Outputs in --out: replay.json (ADE IQM and
// mean, collision rate, minimum gap, replay accuracy per model and group) and replay_episodes.csv.
#include <fmt/core.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_file.h"
#include "evaluation/statistics.h"
#include "evaluation/test_episodes.h"
#include "model_io/model_file.h"
#include "sumo/sumo_replay.h"
#include "common/cli_checks.h"

namespace aida::sumo_cli {
namespace {

namespace fs = std::filesystem;

struct ReplayArgs {
  std::string data, out, speed_mode = "model";
  std::vector<std::string> models;
  int episodes = 100;
  std::uint64_t seed = 0;
  bool gui = false;
  int gui_delay_ms = 0;
};

int RunReplay(const ReplayArgs& a) {
  if (!a.out.empty()) RequireWritableDirectory(a.out, "--out");
  const int speed_mode = ParseSpeedMode(a.speed_mode);
  if (a.gui && a.models.size() != 1) throw InputError({"command line", 0, "--gui"}, "--gui shows one model: give one --model");
  if (!a.gui && a.gui_delay_ms > 0) throw InputError({"command line", 0, "--gui-delay"}, "--gui-delay needs --gui");
  for (const std::string& m : a.models) model_io::ReadModelFile(m);  // every model valid before any run
  const preprocess::Dataset dataset = preprocess::ReadDataset(a.data);
  std::map<std::string, std::vector<frenet_sim::ReplayEpisode>> chosen;
  for (const auto& [group, episodes] : evaluation::TestEpisodesByGroup(dataset, a.data)) {
    for (const preprocess::Episode* e : evaluation::SeededChoice(episodes, a.episodes, a.seed)) chosen[group].push_back(frenet_sim::ReplayEpisodeOf(*e));
  }
  std::ostringstream csv;
  csv << "model,group,episode,steps,ade_m,min_gap_m,collision,first_collision_s,lead_max_error_m\n";
  nlohmann::json results = nlohmann::json::object();
  fmt::print("aida-sumo replay: {} model(s), up to {} episodes per group, seed {}, speed mode {}\n", a.models.size(), a.episodes, a.seed,
             speed_mode);
  fmt::print("  {:<28} {:<8} {:>9} {:>11} {:>11} {:>13} {:>14}\n", "model", "group", "episodes", "ADE IQM m", "ADE mean m", "collisions %",
             "lead error m");
  for (const std::string& model : a.models) {
    const std::string name = fs::path(model).stem().string();
    std::map<std::string, std::vector<sumo::SumoReplayResult>> by_group;
    if (a.gui) {
      // sumo-gui starts once per process, so every group's episodes share one GUI simulation (each on its
      // own road, as always) and are split back afterwards. The egos' ids, and so the streams a stochastic
      // model samples from, differ from the headless run's one simulation per group.
      std::vector<frenet_sim::ReplayEpisode> all;
      std::vector<std::string> group_of;
      for (const auto& [group, replays] : chosen) {
        all.insert(all.end(), replays.begin(), replays.end());
        group_of.insert(group_of.end(), replays.size(), group);
      }
      const std::vector<sumo::SumoReplayResult> r =
          sumo::ReplayInSumo(all, model, {fs::path(a.out) / "sumo" / (name + "-gui"), a.seed, speed_mode, true, a.gui_delay_ms});
      for (std::size_t i = 0; i < r.size(); ++i) by_group[group_of[i]].push_back(r[i]);
    } else {
      for (const auto& [group, replays] : chosen) {
        by_group[group] = sumo::ReplayInSumo(replays, model, {fs::path(a.out) / "sumo" / (name + "-" + group), a.seed, speed_mode});
      }
    }
    for (const auto& [group, r] : by_group) {
      std::vector<double> ades;
      double lead_error_m = 0, min_gap_m = 1e9;
      int collisions = 0;
      for (const auto& e : r) {
        ades.push_back(e.ade_m);
        collisions += e.collision;
        lead_error_m = std::max(lead_error_m, e.lead_max_error_m);
        min_gap_m = std::min(min_gap_m, e.min_gap_m);
        csv << fmt::format("{},{},{},{},{:.6g},{:.6g},{},{:.6g},{:.3g}\n", name, group, e.dataset_episode, e.steps, e.ade_m, e.min_gap_m,
                           e.collision ? 1 : 0, e.first_collision_s, e.lead_max_error_m);
      }
      const double rate = 100.0 * collisions / static_cast<double>(std::max<std::size_t>(1, r.size()));
      results[name][group] = {{"model_file", model}, {"episodes", r.size()}, {"ade_iqm_m", evaluation::InterquartileMean(ades)},
                              {"ade_mean_m", evaluation::Mean(ades)}, {"collisions", collisions}, {"collision_rate_percent", rate},
                              {"min_gap_m", min_gap_m}, {"lead_max_error_m", lead_error_m}};
      fmt::print("  {:<28} {:<8} {:>9} {:>11.3f} {:>11.3f} {:>13.1f} {:>14.2g}\n", name, group, r.size(), evaluation::InterquartileMean(ades),
                 evaluation::Mean(ades), rate, lead_error_m);
    }
  }
  WriteFileAtomically(fs::path(a.out) / "replay_episodes.csv", [&](std::ostream& os) { os << csv.str(); });
  WriteJsonFile(fs::path(a.out) / "replay.json",
                {{"data", a.data}, {"data_hash", dataset.content_hash}, {"episodes_per_group", a.episodes}, {"seed", a.seed},
                 {"speed_mode", speed_mode}, {"ade", "mean |s_sim - s_recorded| of the ego centre (longitudinal; one lane)"},
                 {"results", results}},
                1);
  fmt::print("  -> {}/{{replay.json, replay_episodes.csv}}\n", a.out);
  if (a.gui) {
    // Every output is committed. As `run --gui` does, a GUI replay ends here: the GUI libraries' exit-time
    // teardown is skipped (sumo-gui's close can hang, and fontconfig keeps allocations to the end).
    std::fflush(stdout);
    std::fflush(stderr);
    std::_Exit(kExitOk);
  }
  return kExitOk;
}

}  // namespace

CommandRunner RegisterReplay(CLI::App& app) {
  auto a = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand("replay", "models follow recorded leads inside SUMO: ADE, collisions, minimum gap");
  cmd->add_option("--data", a->data, "car-following dataset (aida preprocess)")->required();
  cmd->add_option("--model", a->models, "model file (repeatable)")->required();
  cmd->add_option("--out,-o", a->out, "output directory")->required();
  cmd->add_option("--episodes", a->episodes, "random test episodes per lane group")->capture_default_str();
  cmd->add_option("--seed", a->seed, "seed of the episode choice (as aida evaluate online) and the agents")->capture_default_str();
  cmd->add_option("--speed-mode", a->speed_mode, "model, safe or a SUMO speed mode")->capture_default_str();
  cmd->add_flag("--gui", a->gui, "watch the replay in sumo-gui, in this process (needs a display: xvfb-run -a without one)");
  cmd->add_option("--gui-delay", a->gui_delay_ms, "with --gui: milliseconds of delay per step")->capture_default_str();
  cmd->get_option("--episodes")->check(aida::cli_checks::IntegerIn(1));
  cmd->get_option("--gui-delay")->check(aida::cli_checks::IntegerIn(0, 10000));
  cmd->get_option("--seed")->check(aida::cli_checks::Seed());
  return [a] { return RunReplay(*a); };
}

}  // namespace aida::sumo_cli
