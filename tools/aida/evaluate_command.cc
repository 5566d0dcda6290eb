// `aida evaluate offline|online`: the paper's evaluation (Sec. V-C) of one or more model files on the test
// episodes of a dataset, per lane group.
//   offline: <out>/offline.json (per model and group: episodes, IQM and mean of the per-episode MAE),
//            offline_episodes.csv (every episode's MAE), offline_traces.csv (per-step prediction mean and sd
//            of a seeded choice of episodes per group).
//   online:  the Frenet simulator on a seeded choice of test episodes per group (paper: 100):
//            <out>/online.json (ADE IQM and mean, collision rate per episode and contacts per hour driven,
//            severity, per model and group), online_episodes.csv (ADE, minimum gap, collision, first contact
//            time and relative speed, contacts, overlap time, end reason; a collision does not end an
//            episode), online_ade_over_time.csv (mean deviation per step),
//            online_beliefs_<model>.csv (AIDA models: b_t and pi(a|b_t) per step of the collision episodes,
//            up to 3 per group, and of the worst-ADE episode of each group).
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>
#include <sstream>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/json_file.h"
#include "core/progress.h"
#include "core/random.h"
#include "dds/dds_publisher.h"
#include "evaluation/offline.h"
#include "evaluation/statistics.h"
#include "evaluation/test_episodes.h"
#include "frenet_sim/frenet_simulator.h"
#include "model_io/agent_factory.h"
#include "model_io/model_file.h"
#include "common/cli_checks.h"

namespace aida::cli {
namespace {

namespace fs = std::filesystem;

struct EvaluateArgs {
  std::string data, out;
  std::vector<std::string> models;
  int samples = 30, trace_episodes = 3, episodes = 100;
  std::uint64_t seed = 0;
  std::int64_t trace_seed = -1;  // seed of the traced episodes' choice; -1: `seed`
  bool quiet = false, dds = false;
  int dds_domain = 0;
  double dds_wait_s = 0;
};

using evaluation::SeededOrder;
using evaluation::TestEpisodesByGroup;

// Results are keyed by the model file's stem: two models of the same file name would overwrite each other.
void RequireDistinctModelNames(const std::vector<std::string>& models) {
  std::map<std::string, std::string> by_name;
  for (const std::string& path : models) {
    const auto [it, added] = by_name.emplace(fs::path(path).stem().string(), path);
    if (!added) throw InputError({path, 0, "--model"}, "has the same name as " + it->second + " (results are keyed by file name)");
  }
}

int RunOffline(const EvaluateArgs& a) {
  RequireWritableDirectory(a.out, "--out");
  RequireDistinctModelNames(a.models);
  const preprocess::Dataset dataset = preprocess::ReadDataset(a.data);
  const auto test_by_group = TestEpisodesByGroup(dataset, a.data);
  nlohmann::json results = nlohmann::json::object();
  std::ostringstream episodes_csv, traces_csv;
  episodes_csv << "model,group,episode,steps,mae_mps2\n";
  traces_csv << "model,group,episode,t,accel_mps2,predicted_mean_mps2,predicted_sd_mps2\n";
  fmt::print("aida evaluate offline: {} model(s), {} samples per step, seed {}\n", a.models.size(), a.samples, a.seed);
  fmt::print("  {:<28} {:<8} {:>9} {:>14} {:>14}\n", "model", "group", "episodes", "MAE IQM m/s^2", "MAE mean");
  for (const std::string& path : a.models) {
    const model_io::AgentFactory factory(model_io::ReadModelFile(path), path);
    const auto agent = factory.Make();
    const std::string name = fs::path(path).stem().string();
    for (const auto& [group, episodes] : test_by_group) {
      const auto data = training::MakeTrainingEpisodes(episodes, factory.model().discretisation);
      // Seeded per model and group, so every model sees the same sampling stream and traced episodes (with
      // --trace-seed, the same traced episodes for models evaluated with different seeds).
      std::mt19937_64 rng(a.seed);
      std::mt19937_64 trace_rng(a.trace_seed >= 0 ? static_cast<std::uint64_t>(a.trace_seed) : a.seed);
      std::vector<int> traced = SeededOrder(data.size(), a.trace_seed >= 0 ? trace_rng : rng);
      traced.resize(std::min<std::size_t>(a.trace_episodes, traced.size()));
      std::vector<double> maes;
      Progress progress("offline " + name + " " + group, static_cast<long>(data.size()), "episodes", !a.quiet);
      for (std::size_t i = 0; i < data.size(); ++i) {
        const auto r = evaluation::EvaluateOfflineEpisode(*agent, data[i], a.samples, rng);
        maes.push_back(r.mae_mps2);
        episodes_csv << fmt::format("{},{},{},{},{:.6g}\n", name, group, r.dataset_episode, data[i].num_steps(), r.mae_mps2);
        if (std::find(traced.begin(), traced.end(), static_cast<int>(i)) != traced.end()) {
          for (int t = 0; t < data[i].num_steps(); ++t) {
            traces_csv << fmt::format("{},{},{},{},{:.6g},{:.6g},{:.6g}\n", name, group, r.dataset_episode, t, data[i].accel_mps2[t],
                                      r.predicted_mean_mps2[t], r.predicted_sd_mps2[t]);
          }
        }
        progress.Update(static_cast<long>(i + 1), "");
      }
      progress.Finish();
      const double iqm = evaluation::InterquartileMean(maes);
      const double mean = evaluation::Mean(maes);
      results[name][group] = {{"model_file", path}, {"model_type", factory.model().model_type}, {"episodes", maes.size()},
                              {"mae_iqm_mps2", iqm}, {"mae_mean_mps2", mean}};
      fmt::print("  {:<28} {:<8} {:>9} {:>14.4f} {:>14.4f}\n", name, group, maes.size(), iqm, mean);
    }
  }
  fs::create_directories(a.out);
  WriteFileAtomically(fs::path(a.out) / "offline_episodes.csv", [&](std::ostream& os) { os << episodes_csv.str(); });
  WriteFileAtomically(fs::path(a.out) / "offline_traces.csv", [&](std::ostream& os) { os << traces_csv.str(); });
  WriteJsonFile(fs::path(a.out) / "offline.json",
                {{"data", a.data}, {"data_hash", dataset.content_hash}, {"samples_per_step", a.samples}, {"seed", a.seed},
                 {"results", results}},
                1);
  fmt::print("  -> {}/{{offline.json, offline_episodes.csv, offline_traces.csv}}\n", a.out);
  return kExitOk;
}

// Per-step belief and action distribution of one closed-loop episode (agents with beliefs).
struct BeliefTrace {
  std::vector<features::CarFollowingObservation> observations;
  std::vector<double> accel_mps2;
  std::vector<Eigen::VectorXd> beliefs, policies;

  void Clear() {
    observations.clear();
    accel_mps2.clear();
    beliefs.clear();
    policies.clear();
  }
};

std::string BeliefTraceHeader(Eigen::Index num_states, Eigen::Index num_actions) {
  std::string h = "model,group,episode,selection,t,gap_m,rel_speed_mps,tau_inv_per_s,speed_mps,accel_mps2";
  for (Eigen::Index s = 0; s < num_states; ++s) h += ",b" + std::to_string(s);
  for (Eigen::Index k = 0; k < num_actions; ++k) h += ",pi" + std::to_string(k);
  return h + "\n";
}

void AppendBeliefTrace(std::ostringstream& csv, const std::string& prefix, const BeliefTrace& trace) {
  for (std::size_t t = 0; t < trace.beliefs.size(); ++t) {
    const auto& o = trace.observations[t];
    csv << fmt::format("{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}", prefix, t, o.gap_m, o.rel_speed_mps, o.tau_inv_per_s,
                       o.speed_mps, trace.accel_mps2[t]);
    for (double b : trace.beliefs[t]) csv << fmt::format(",{:.5g}", b);
    for (double p : trace.policies[t]) csv << fmt::format(",{:.5g}", p);
    csv << '\n';
  }
}

int RunOnline(const EvaluateArgs& a) {
  RequireWritableDirectory(a.out, "--out");
  RequireDistinctModelNames(a.models);
  const preprocess::Dataset dataset = preprocess::ReadDataset(a.data);
  const auto test_by_group = TestEpisodesByGroup(dataset, a.data);
  // The same seeded choice of episodes for every model.
  std::map<std::string, std::vector<frenet_sim::ReplayEpisode>> chosen;
  for (const auto& [group, episodes] : test_by_group) {
    for (const preprocess::Episode* e : evaluation::SeededChoice(episodes, a.episodes, a.seed)) {
      chosen[group].push_back(frenet_sim::ReplayEpisodeOf(*e));
    }
  }
  std::vector<model_io::AgentFactory> factories;
  for (const std::string& path : a.models) factories.emplace_back(model_io::ReadModelFile(path), path);
  nlohmann::json results = nlohmann::json::object();
  std::ostringstream episodes_csv, over_time_csv;
  std::map<std::string, std::string> beliefs_csv_by_model;
  episodes_csv << "model,group,episode,steps,ade_m,min_gap_m,collision,first_collision_s,contact_rel_speed_mps,contacts,overlap_s,end\n";
  constexpr int kTracedCollisions = 3;
  over_time_csv << "model,group,t_s,mean_deviation_m,episodes\n";
  fmt::print("aida evaluate online: {} model(s), up to {} episodes per group, seed {}\n", a.models.size(), a.episodes, a.seed);
  fmt::print("  {:<28} {:<8} {:>9} {:>12} {:>12} {:>14} {:>12}\n", "model", "group", "episodes", "ADE IQM m", "ADE mean m", "collisions %", "contacts");
  // --dds: every simulated step on the DDS topics; the vehicle id is "<model>/<episode>", the simulation time
  // the time since the episode's start.
  std::unique_ptr<dds::StepPublisher> publisher;
  if (a.dds) {
    publisher = std::make_unique<dds::StepPublisher>(dds::PublisherOptions{a.dds_domain, "aida evaluate online", a.data, a.seed, 0.1});
    if (a.dds_wait_s > 0 && !publisher->WaitForSubscriber(a.dds_wait_s)) fmt::print("  DDS: no subscriber after {:.1f} s; publishing anyway\n", a.dds_wait_s);
  }
  std::string vehicle;
  std::uint32_t model_id = 0;
  for (std::size_t m = 0; m < factories.size(); ++m) {
    if (publisher) model_id = publisher->AddModel(a.models[m], factories[m].model());
    const auto agent = factories[m].Make();
    const std::string name = fs::path(a.models[m]).stem().string();
    // AIDA agents are traced; the trace is kept for collisions and the worst-ADE episode.
    const bool traced = factories[m].model().model_type == "aida";
    std::ostringstream beliefs_csv;
    BeliefTrace trace, worst_trace;
    const frenet_sim::StepObserver record = [&, traced](int step, const features::CarFollowingObservation& o,
                                                        const models::DriverAgent& driver, double accel_mps2) {
      if (publisher) {
        // Flushed per sample: the step topic keeps the last sample per vehicle, and one vehicle steps here.
        publisher->PublishStep(vehicle, model_id, 0.1 * step, o, driver, accel_mps2, accel_mps2, accel_mps2);
        publisher->Flush();
      }
      if (!traced) return;
      trace.observations.push_back(o);
      trace.accel_mps2.push_back(accel_mps2);
      trace.beliefs.push_back(driver.Belief());
      trace.policies.push_back(driver.ActionProbabilities());
    };
    if (traced) {
      const auto& model = factories[m].model();
      const auto layout = model_io::AidaLayoutOf(model.hyperparameters, static_cast<int>(model.discretisation.mixture.num_components()),
                                                 a.models[m]);
      beliefs_csv << BeliefTraceHeader(layout.num_states, layout.num_actions);
    }
    for (const auto& [group, replays] : chosen) {
      std::mt19937_64 rng(a.seed + 1);
      std::vector<double> ades, deviation_sum;
      std::vector<int> deviation_count;
      int collisions = 0, contacts = 0, worst_episode = -1;
      double worst_ade_m = -1, driven_s = 0, overlap_s = 0;
      std::vector<double> contact_closing_mps, first_contact_s;
      for (const auto& replay : replays) {
        ThrowIfInterrupted();
        trace.Clear();
        if (publisher) {
          vehicle = fmt::format("{}/{}", name, replay.dataset_episode);
          publisher->PublishEvent(dds::EventKind::kAttach, vehicle, 0.0, "", a.models[m]);
        }
        const frenet_sim::OnlineResult r = frenet_sim::Simulate(*agent, replay, rng, {}, traced || publisher ? &record : nullptr);
        if (publisher) {
          if (r.collision) publisher->PublishEvent(dds::EventKind::kCollision, vehicle, r.first_collision_s, "lead", "frenet");
          publisher->PublishEvent(dds::EventKind::kDetach, vehicle, 0.1 * r.steps, "", frenet_sim::EndReasonName(r.end));
          publisher->Flush();
        }
        ades.push_back(r.ade_m);
        if (traced && r.collision && collisions < kTracedCollisions) {
          AppendBeliefTrace(beliefs_csv, fmt::format("{},{},{},collision", name, group, r.dataset_episode), trace);
        }
        if (traced && r.ade_m > worst_ade_m) {
          worst_ade_m = r.ade_m;
          worst_episode = r.dataset_episode;
          std::swap(worst_trace, trace);
        }
        collisions += r.collision;
        contacts += r.num_contacts;
        driven_s += 0.1 * std::max(0, r.steps - 1);
        overlap_s += r.overlap_s;
        if (r.collision) {
          contact_closing_mps.push_back(-r.contact_rel_speed_mps);
          first_contact_s.push_back(r.first_collision_s);
        }
        episodes_csv << fmt::format("{},{},{},{},{:.6g},{:.6g},{},{:.6g},{:.6g},{},{:.6g},{}\n", name, group, r.dataset_episode, r.steps,
                                    r.ade_m, r.min_gap_m, r.collision ? 1 : 0, r.first_collision_s, r.contact_rel_speed_mps,
                                    r.num_contacts, r.overlap_s, frenet_sim::EndReasonName(r.end));
        if (deviation_sum.size() < r.deviation_m.size()) {
          deviation_sum.resize(r.deviation_m.size(), 0.0);
          deviation_count.resize(r.deviation_m.size(), 0);
        }
        for (std::size_t t = 0; t < r.deviation_m.size(); ++t) {
          deviation_sum[t] += r.deviation_m[t];
          deviation_count[t] += 1;
        }
      }
      if (worst_episode >= 0) {
        AppendBeliefTrace(beliefs_csv, fmt::format("{},{},{},worst_ade", name, group, worst_episode), worst_trace);
      }
      for (std::size_t t = 0; t < deviation_sum.size(); ++t) {
        over_time_csv << fmt::format("{},{},{:.1f},{:.6g},{}\n", name, group, 0.1 * static_cast<double>(t),
                                     deviation_sum[t] / deviation_count[t], deviation_count[t]);
      }
      const double iqm = evaluation::InterquartileMean(ades);
      const double mean = evaluation::Mean(ades);
      const double rate = 100.0 * collisions / static_cast<double>(replays.size());
      const double per_hour = driven_s > 0 ? contacts / (driven_s / 3600.0) : 0.0;
      // Severity: the closing speed -dv at first contact, median over the colliding episodes (null when none).
      const auto median_or_null = [](std::vector<double> v) {
        return v.empty() ? nlohmann::json() : nlohmann::json(evaluation::Median(std::move(v)));
      };
      results[name][group] = {{"model_file", a.models[m]}, {"model_type", factories[m].model().model_type},
                              {"episodes", replays.size()}, {"ade_iqm_m", iqm}, {"ade_mean_m", mean},
                              {"collisions", collisions}, {"collision_rate_percent", rate},
                              {"contacts", contacts}, {"driven_h", driven_s / 3600.0}, {"contacts_per_hour", per_hour},
                              {"overlap_share_percent", driven_s > 0 ? 100.0 * overlap_s / driven_s : 0.0},
                              {"median_contact_closing_speed_mps", median_or_null(contact_closing_mps)},
                              {"median_first_contact_s", median_or_null(first_contact_s)}};
      fmt::print("  {:<28} {:<8} {:>9} {:>12.3f} {:>12.3f} {:>14.1f} {:>10.1f}/h\n", name, group, replays.size(), iqm, mean, rate, per_hour);
    }
    if (traced) beliefs_csv_by_model[name] = beliefs_csv.str();
  }
  fs::create_directories(a.out);
  WriteFileAtomically(fs::path(a.out) / "online_episodes.csv", [&](std::ostream& os) { os << episodes_csv.str(); });
  WriteFileAtomically(fs::path(a.out) / "online_ade_over_time.csv", [&](std::ostream& os) { os << over_time_csv.str(); });
  for (const auto& [name, csv] : beliefs_csv_by_model) {
    const std::string& text = csv;  // a structured binding cannot be captured in C++17
    WriteFileAtomically(fs::path(a.out) / ("online_beliefs_" + name + ".csv"), [&](std::ostream& os) { os << text; });
  }
  WriteJsonFile(fs::path(a.out) / "online.json",
                {{"data", a.data}, {"data_hash", dataset.content_hash}, {"episodes_per_group", a.episodes}, {"seed", a.seed},
                 {"results", results}},
                1);
  fmt::print("  -> {}/{{online.json, online_episodes.csv, online_ade_over_time.csv{}}}\n", a.out,
             beliefs_csv_by_model.empty() ? "" : ", online_beliefs_<model>.csv");
  return kExitOk;
}

}  // namespace

CommandRunner RegisterEvaluate(CLI::App& app) {
  auto a = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = app.add_subcommand("evaluate", "evaluate trained models: offline (predict recorded actions) or online (Frenet closed loop)");
  cmd->require_subcommand(1);
  CLI::App* offline = cmd->add_subcommand("offline", "MAE of sampled actions against the recorded ones, IQM per lane group");
  offline->add_option("--data", a->data, "dataset whose test episodes are predicted")->required();
  offline->add_option("--model", a->models, "model file (repeatable)")->required();
  offline->add_option("--out,-o", a->out, "output directory")->required();
  offline->add_option("--samples", a->samples, "sampled actions per step")->capture_default_str();
  offline->add_option("--trace-episodes", a->trace_episodes, "episodes per group with per-step traces")->capture_default_str();
  offline->add_option("--seed", a->seed, "seed of the action samples and the traced episodes")->capture_default_str();
  offline->add_option("--trace-seed", a->trace_seed, "seed of the traced episodes' choice alone (default: --seed)");
  offline->add_flag("--quiet,-q", a->quiet, "no progress output");
  CLI::App* online = cmd->add_subcommand("online", "closed loop in the Frenet simulator: ADE and lead-vehicle collisions");
  online->add_option("--data", a->data, "dataset whose test episodes are replayed")->required();
  online->add_option("--model", a->models, "model file (repeatable)")->required();
  online->add_option("--out,-o", a->out, "output directory")->required();
  online->add_option("--episodes", a->episodes, "random test episodes per lane group")->capture_default_str();
  online->add_option("--seed", a->seed, "seed of the episode choice and the agents' sampling")->capture_default_str();
  online->add_flag("--dds", a->dds, "publish every simulated step on Cyclone DDS (loopback config by default)");
  online->add_option("--dds-domain", a->dds_domain, "DDS domain id")->capture_default_str();
  online->add_option("--dds-wait", a->dds_wait_s, "wait up to this many seconds for a subscriber before simulating");
  offline->get_option("--samples")->check(aida::cli_checks::IntegerIn(1, 100000));
  offline->get_option("--trace-episodes")->check(aida::cli_checks::IntegerIn(0));
  offline->get_option("--seed")->check(aida::cli_checks::Seed());
  offline->get_option("--trace-seed")->check(aida::cli_checks::Seed());
  online->get_option("--episodes")->check(aida::cli_checks::IntegerIn(1));
  online->get_option("--seed")->check(aida::cli_checks::Seed());
  online->get_option("--dds-domain")->check(aida::cli_checks::IntegerIn(0, 232));
  online->get_option("--dds-wait")->check(aida::cli_checks::FiniteIn(0, 86400));
  return [a, offline, online] {
    if (offline->parsed()) return RunOffline(*a);
    if (online->parsed()) return RunOnline(*a);
    return kExitUsage;
  };
}

}  // namespace aida::cli
