// `aida-sumo bench`: the cost of model-driven vehicles in SUMO. A 4-lane straight highway of 500 m edges
// (as imported highways are split; SUMO's own step then includes edge transitions and route look-ahead)
// with N vehicles (default 1000) in dense traffic at 0.1 s steps, lane changes by SUMO's LC2013 in every
// variant, run once with SUMO's built-in IDM and once per agent (our IDM with the same parameters, and the
// AIDA / BC-RNN model files given) driving every vehicle. In a repetition every variant's simulation runs in
// a process of its own and the variants take turns every --block-steps steps (lockstep_child.h), so they
// share the machine's speed of the moment. Each variant's ratio is the median over repetitions of its time
// over the built-in run's of the same repetition (paired), with the fastest repetitions' ratio beside it.
// Targets (issue 17): IDM agent <= 1.15x, AIDA <= 1.35x, BC-RNN <= 1.6x.
#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "command.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/json_file.h"
#include "model_io/model_file.h"
#include "streaming.h"
#include "sumo/agent_controller.h"
#include "sumo/straight_network.h"
#include "sumo/sumo_session.h"
#include "common/cli_checks.h"
#include "lockstep_child.h"

namespace aida::sumo_cli {
namespace {

namespace fs = std::filesystem;

struct BenchArgs {
  int vehicles = 1000, steps = 300, repetitions = 7, block_steps = 10;
  std::string aida, bc_rnn, out, work = "/tmp/aida-sumo-bench";
  bool dds = false;
};

constexpr int kLanes = 4;
// The controller's phases (sumo::ControllerTimes), in microseconds, and their names in the JSON.
std::array<double, kControllerPhases> PhasesUs(const sumo::ControllerTimes& t) {
  return {1e6 * t.read_s, 1e6 * t.report_s, 1e6 * t.agents_s, 1e6 * t.command_s, 1e6 * t.after_step_s};
}
constexpr const char* kPhaseNames[kControllerPhases] = {"read", "report", "agents", "command", "after_step"};
constexpr double kSpacing_m = 24, kSegment_m = 500;

// The IDM every variant uses: SUMO's vType attributes and our model file share these values.
constexpr double kV0 = 20, kTau = 1.2, kMinGap = 2, kAccel = 1.0, kDecel = 2.0;

void WriteIdmModel(const fs::path& path, const std::string& template_model) {
  model_io::ModelFile m = model_io::ReadModelFile(template_model);  // a valid file for its discretisation
  m.model_type = "idm";
  m.hyperparameters = {{"parameter_names", {"v0_mps", "tau_s", "d0_m", "a_max_mps2", "b_mps2", "sigma_mps2"}}};
  m.parameters.resize(6);
  m.parameters << kV0, kTau, kMinGap, kAccel, kDecel, 0.3;
  model_io::WriteModelFile(path, m);
}

fs::path WriteRoutes(const fs::path& dir, const std::string& variant, const std::string& model, int vehicles,
                     const sumo::StraightNetworkSpec& road, double front_m) {
  const fs::path path = dir / (variant + ".rou.xml");
  std::ofstream f(path);
  f << fmt::format("<routes>\n  <vType id=\"car\" carFollowModel=\"IDM\" length=\"4.5\" minGap=\"{}\" maxSpeed=\"{}\" accel=\"{}\" decel=\"{}\" "
                   "tau=\"{}\" sigma=\"0\" speedDev=\"0\" emergencyDecel=\"9\">\n",
                   kMinGap, kV0, kAccel, kDecel, kTau);
  if (!model.empty()) f << fmt::format("    <param key=\"aida.model\" value=\"{}\"/>\n", model);
  f << "  </vType>\n";
  for (int i = 0; i < vehicles; ++i) {
    const int lane = i % kLanes, slot = i / kLanes;
    const double x_m = front_m - slot * kSpacing_m - (lane % 2) * 0.5 * kSpacing_m;
    const sumo::StraightPosition at = sumo::PositionOnStraightRoad(road, 0, x_m);
    f << fmt::format("  <vehicle id=\"v{}\" type=\"car\" depart=\"0\" departLane=\"{}\" departPos=\"{:.1f}\" departSpeed=\"{}\" "
                     "insertionChecks=\"none\">\n    <route edges=\"{}\"/>\n  </vehicle>\n",
                     i, lane, at.pos_m, 10 + lane, sumo::RouteFromStraightPosition(road, 0, x_m));
  }
  f << "</routes>\n";
  return path;
}

// One variant's simulation (made in its own process, see lockstep_child.h): the insertion step untimed, then
// blocks of steps timed whole (reading SUMO, the agents, commanding, SUMO's step, publishing) and within
// SUMO's own step; the vehicle count that normalises them is read outside the timed part. A block's first
// step is not timed: it pays for the caches the other variants' processes took in their turns (at 1000
// vehicles it costs about twice a later step), which a simulation running alone does not. With `dds`,
// every agent step is published on DDS (domain 0).
class BenchRun final : public SteppedRun {
 public:
  BenchRun(const fs::path& net, const fs::path& routes, bool controlled, bool dds) : session_(SessionArgs(net, routes)) {
    session_.Step();
    if (controlled) controller_ = std::make_unique<sumo::AgentController>(session_.traffic(), sumo::ControllerOptions{});
    if (controller_ && dds) {
      publisher_ = std::make_unique<dds::StepPublisher>(dds::PublisherOptions{0, "aida-sumo-bench", "bench highway", 1, 0.1});
      StreamController(*controller_, *publisher_);
    }
  }

  BlockCost Advance(int steps) override {
    using Clock = std::chrono::steady_clock;
    BlockCost cost;
    Clock::duration timed{}, in_step{};
    for (int s = 0; s < steps; ++s) {
      const bool timed_step = s > 0;
      if (timed_step) cost.vehicle_steps += session_.VehicleCount();
      const std::array<double, kControllerPhases> phases_before = PhasesUs(controller_ ? controller_->times() : sumo::ControllerTimes{});
      const auto start = Clock::now();
      if (controller_) controller_->BeforeStep();
      const auto step_start = Clock::now();
      session_.Step();
      const auto step_end = Clock::now();
      if (controller_) controller_->AfterStep();
      if (publisher_) publisher_->Flush();
      if (!timed_step) continue;
      timed += Clock::now() - start;
      in_step += step_end - step_start;
      if (controller_) {
        const std::array<double, kControllerPhases> phases = PhasesUs(controller_->times());
        for (int p = 0; p < kControllerPhases; ++p) cost.controller_us[p] += phases[p] - phases_before[p];
      }
    }
    cost.timed_us = 1e6 * std::chrono::duration<double>(timed).count();
    cost.sumo_step_us = 1e6 * std::chrono::duration<double>(in_step).count();
    return Counted(cost);
  }

  BlockCost Finish() override {
    if (publisher_) publisher_->WaitUntilWritten();
    return Counted({});
  }

 private:
  static std::vector<std::string> SessionArgs(const fs::path& net, const fs::path& routes) {
    std::vector<std::string> args = sumo::PinnedSumoOptions(1);
    args.insert(args.end(), {"-n", net.string(), "-r", routes.string()});
    return args;
  }
  BlockCost Counted(BlockCost cost) const {
    if (publisher_) {
      cost.samples = publisher_->samples();
      cost.dropped_samples = publisher_->dropped_samples();
      cost.payload_bytes = static_cast<long>(publisher_->payload_bytes());
    }
    return cost;
  }

  sumo::SumoSession session_;
  std::unique_ptr<sumo::AgentController> controller_;
  std::unique_ptr<dds::StepPublisher> publisher_;
};

// Per vehicle-step of a repetition, in microseconds: in total and within SUMO's step.
struct RunTime {
  double total_us = 0, sumo_step_us = 0;
  std::array<double, kControllerPhases> controller_us{};  // the controller's phases (PhasesUs)
};

nlohmann::json PhasesJson(const RunTime& t) {
  nlohmann::json phases;
  for (int p = 0; p < kControllerPhases; ++p) phases[kPhaseNames[p]] = t.controller_us[p];
  return phases;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int RunBench(const BenchArgs& a) {
  const fs::path work = a.work;
  // The platoon's front starts 50 m past its tail's length; 3 km of road ahead.
  const double front_m = 50 + (a.vehicles / kLanes + 1) * kSpacing_m;
  const sumo::StraightNetworkSpec road{1, kLanes, front_m + 3000, 30.0, 50.0, kSegment_m};
  const fs::path net = sumo::BuildStraightNetwork(work, road);
  struct Variant {
    std::string name, model;
    double target;  // ratio to the built-in run (with DDS: to the same model without DDS)
    std::vector<RunTime> runs;
    fs::path routes;
    bool dds = false;
  };
  std::vector<Variant> variants = {{"sumo-idm", "", 1.0, {}, {}}};
  const std::string template_model = !a.aida.empty() ? a.aida : a.bc_rnn;
  if (template_model.empty()) throw InputError({"--aida/--bc-rnn", 0, ""}, "give at least one trained model file (its discretisation is reused)");
  WriteIdmModel(work / "idm-agent.json", template_model);
  variants.push_back({"idm-agent", (work / "idm-agent.json").string(), 1.15, {}, {}});
  if (!a.aida.empty()) variants.push_back({"aida", fs::absolute(a.aida).string(), 1.35, {}, {}});
  if (!a.bc_rnn.empty()) variants.push_back({"bc-rnn", fs::absolute(a.bc_rnn).string(), 1.6, {}, {}});
  // Publishing every AIDA step (a monitor may subscribe: aida-monitor -q, same domain 0).
  if (a.dds && !a.aida.empty()) variants.push_back({"aida+dds", fs::absolute(a.aida).string(), 1.10, {}, {}, true});
  for (Variant& v : variants) v.routes = WriteRoutes(work, v.name, v.model, a.vehicles, road, front_m);
  fmt::print("aida-sumo bench: {} vehicles on {} lanes ({:.1f} km in {:.0f} m edges), {} steps of 0.1 s, {} repetitions; the variants "
             "take turns every {} steps\n",
             a.vehicles, kLanes, road.length_m / 1000, kSegment_m, a.steps, a.repetitions, a.block_steps);
  BlockCost dds_totals;  // the publisher's counters, summed over repetitions
  for (int r = 0; r < a.repetitions; ++r) {
    // A repetition: every variant's simulation made afresh in its own process, then stepped a block at a
    // time, the variants in turn (each going first in turn).
    std::fflush(nullptr);
    std::vector<std::unique_ptr<LockstepChild>> runs;
    for (const Variant& v : variants) {
      runs.push_back(std::make_unique<LockstepChild>(
          v.name, [&net, &v] { return std::make_unique<BenchRun>(net, v.routes, !v.model.empty(), v.dds); }));
    }
    for (auto& run : runs) run->WaitReady();
    const std::size_t n = runs.size();
    std::vector<BlockCost> sum(n);
    for (int done = 0, block = 0; done < a.steps; ++block) {
      ThrowIfInterrupted();  // Ctrl-C: the children die with their handles
      const int steps = std::min(a.block_steps, a.steps - done);
      for (std::size_t j = 0; j < n; ++j) {
        const std::size_t i = (j + static_cast<std::size_t>(block)) % n;
        const BlockCost c = runs[i]->Advance(steps);
        sum[i].timed_us += c.timed_us;
        sum[i].sumo_step_us += c.sumo_step_us;
        sum[i].vehicle_steps += c.vehicle_steps;
        for (int p = 0; p < kControllerPhases; ++p) sum[i].controller_us[p] += c.controller_us[p];
      }
      done += steps;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const BlockCost last = runs[i]->Finish();
      if (variants[i].dds) {
        dds_totals.samples += last.samples;
        dds_totals.dropped_samples += last.dropped_samples;
        dds_totals.payload_bytes += last.payload_bytes;
      }
      const double vehicle_steps = static_cast<double>(std::max(1L, sum[i].vehicle_steps));
      RunTime t{sum[i].timed_us / vehicle_steps, sum[i].sumo_step_us / vehicle_steps, {}};
      for (int p = 0; p < kControllerPhases; ++p) t.controller_us[p] = sum[i].controller_us[p] / vehicle_steps;
      variants[i].runs.push_back(t);
    }
    fmt::print("  repetition {}/{} done\n", r + 1, a.repetitions);
  }
  // The target is judged on the median paired ratio: the VM's speed changes by up to 2x within seconds
  // (other guests), and a repetition's runs take turns every few tens of milliseconds, so their ratio cancels
  // it. The ratio of the fastest repetitions (interference only ever adds time) is printed and kept beside it.
  const auto reference_of = [&](const Variant& v) -> const Variant& {
    return v.dds ? *std::find_if(variants.begin(), variants.end(), [](const Variant& x) { return x.name == "aida"; }) : variants[0];
  };
  const auto fastest = [](const Variant& v) {
    return *std::min_element(v.runs.begin(), v.runs.end(), [](const RunTime& x, const RunTime& y) { return x.total_us < y.total_us; });
  };
  nlohmann::json results = nlohmann::json::array();
  fmt::print("  {:<10} {:>14} {:>14} {:>14} {:>12} {:>8} {:>8} {:>8} {:>6}\n", "variant", "best us/veh-st", "in SUMO's step", "in controller",
             "median us", "ratio", "fastest", "target", "");
  bool all_met = true;
  for (const Variant& v : variants) {
    const Variant& reference = reference_of(v);
    std::vector<double> total, ratios;
    for (std::size_t r = 0; r < v.runs.size(); ++r) {
      total.push_back(v.runs[r].total_us);
      ratios.push_back(v.runs[r].total_us / reference.runs[r].total_us);
    }
    const RunTime best = fastest(v);
    const double ratio = Median(ratios), fastest_ratio = best.total_us / fastest(reference).total_us;
    const bool met = ratio <= v.target;
    all_met &= met;
    fmt::print("  {:<10} {:>14.3f} {:>14.3f} {:>14.3f} {:>12.3f} {:>8.2f} {:>8.2f} {:>8} {:>6}\n", v.name, best.total_us, best.sumo_step_us,
               best.total_us - best.sumo_step_us, Median(total), ratio, fastest_ratio, v.model.empty() ? "-" : fmt::format("{:.2f}x", v.target),
               v.model.empty() ? "" : (met ? "ok" : "MISSED"));
    results.push_back({{"variant", v.name}, {"model", v.model}, {"best_us_per_vehicle_step", best.total_us},
                       {"best_sumo_step_us", best.sumo_step_us}, {"median_us_per_vehicle_step", Median(total)}, {"runs_us", total},
                       {"paired_ratios", ratios}, {"ratio", ratio}, {"fastest_ratio", fastest_ratio}, {"ratio_to", reference.name}, {"target_ratio", v.target}, {"met", met},
                       {"best_controller_us", PhasesJson(best)}});
  }
  // Where the controller's time goes (fastest repetition): reading and commanding are libsumo calls, the
  // same for every model; reporting feeds the summary and the step stream (DDS with --dds); "agents" is the
  // models' own work (with limits, envelope and free-road law).
  fmt::print("  controller, us per vehicle-step (fastest repetition):\n  {:<10} {:>14} {:>10} {:>10} {:>12} {:>15}\n", "variant",
             "reading SUMO", "reporting", "agents", "commanding", "after the step");
  for (const Variant& v : variants) {
    if (v.model.empty()) continue;
    const RunTime best = fastest(v);
    fmt::print("  {:<10} {:>14.3f} {:>10.3f} {:>10.3f} {:>12.3f} {:>15.3f}\n", v.name, best.controller_us[0], best.controller_us[1],
               best.controller_us[2], best.controller_us[3], best.controller_us[4]);
  }
  if (variants.back().dds) {
    // One sample per vehicle-step: samples per second of simulation wall time (fastest run).
    fmt::print("  aida+dds: ratio to aida without DDS; {} samples written ({:.0f} per second), {} dropped by the writer thread, {:.0f} payload "
               "bytes per sample\n",
               dds_totals.samples, 1e6 / fastest(variants.back()).total_us, dds_totals.dropped_samples,
               static_cast<double>(dds_totals.payload_bytes) / static_cast<double>(std::max(1L, dds_totals.samples)));
  }
  if (!a.out.empty()) {
    WriteJsonFile(a.out, {{"vehicles", a.vehicles}, {"steps", a.steps}, {"repetitions", a.repetitions}, {"block_steps", a.block_steps}, {"results", results}}, 1);
  }
  return all_met ? kExitOk : kExitFailure;
}

}  // namespace

CommandRunner RegisterBench(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "cost of model-driven vehicles against SUMO's built-in IDM (ratio in one run)");
  cmd->add_option("--vehicles", a->vehicles, "vehicles on the highway")->capture_default_str();
  cmd->add_option("--steps", a->steps, "timed steps per run")->capture_default_str();
  cmd->add_option("--repetitions", a->repetitions, "runs per variant (median)")->capture_default_str();
  cmd->add_option("--block-steps", a->block_steps, "steps a variant runs before the next takes its turn (the first untimed)")->capture_default_str();
  cmd->add_option("--aida", a->aida, "AIDA model file");
  cmd->add_option("--bc-rnn", a->bc_rnn, "BC-RNN model file");
  cmd->add_option("--out,-o", a->out, "results JSON");
  cmd->add_flag("--dds", a->dds, "also time AIDA with every step published on DDS (domain 0; run aida-monitor -q to subscribe)");
  cmd->add_option("--work", a->work, "scratch directory for the network and routes")->capture_default_str();
  cmd->get_option("--steps")->check(aida::cli_checks::IntegerIn(1));
  cmd->get_option("--repetitions")->check(aida::cli_checks::IntegerIn(1, 1000));
  cmd->get_option("--block-steps")->check(aida::cli_checks::IntegerIn(2));  // the first step of a block is untimed
  return [a] { return RunBench(*a); };
}

}  // namespace aida::sumo_cli
