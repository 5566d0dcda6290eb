// `aida generate`: the embedded default data, recorded from a SUMO scenario in the INTERACTION layout.
#include <fmt/core.h>

#include <filesystem>
#include <ostream>

#include "command.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "core/error.h"
#include "recorder/generator.h"
#include "common/cli_checks.h"

namespace aida::cli {
namespace {

struct GenerateArgs {
  std::string scenario = "scenarios/merging_zs/scenario.json";
  std::string out = "out/data";
  std::uint64_t seed = 1;
  double demand = 1.0, position_noise_m = -1.0;
  double recording_s = -1, warmup_s = -1;
  int recordings = -1;
  bool quiet = false, no_record = false, bench = false;
};

int RunGenerate(const GenerateArgs& args) {
  RequireWritableDirectory(args.out, "--out");
  recorder::ScenarioSpec spec = recorder::ReadScenarioSpec(args.scenario);
  if (args.recording_s > 0) spec.recording_s = args.recording_s;
  if (args.warmup_s >= 0) spec.warmup_s = args.warmup_s;
  if (args.recordings > 0) spec.recordings = args.recordings;
  recorder::GenerateOptions options;
  options.out_dir = args.out;
  options.seed = args.seed;
  options.demand = args.demand;
  options.noise = spec.tracking_noise;
  if (args.position_noise_m >= 0) options.noise.sd_m = args.position_noise_m;
  options.record = !args.no_record;
  options.progress = !args.quiet;
  double baseline_wall_s = 0;
  long baseline_vehicle_steps = 0;
  if (args.bench) {
    // The same scenario and seed run by SUMO alone first, in this process, as the speed baseline.
    recorder::GenerateOptions baseline = options;
    baseline.record = false;
    const recorder::GenerateResult b = recorder::Generate(spec, baseline);
    baseline_wall_s = b.wall_s;
    baseline_vehicle_steps = b.vehicle_steps;
  }
  const recorder::GenerateResult r = recorder::Generate(spec, options);
  if (options.record) {
    WriteJsonFile(std::filesystem::path(args.out) / (spec.name + ".generate.json"), r.summary);
  }
  fmt::print("\nGenerated scenario {} (seed {}, demand x{:.2f}) -> {}\n", spec.name, args.seed, args.demand, args.out);
  fmt::print("  simulated {:.0f} s, vehicles in demand {}, vehicle-steps {}, collisions {}\n",
             spec.warmup_s + spec.recordings * spec.recording_s, r.vehicles_inserted, r.vehicle_steps, r.collisions);
  if (options.record) {
    fmt::print("  {:<44} {:>9} {:>7}\n", "recording", "rows", "tracks");
    for (const auto& rec : r.summary["recordings"]) {
      fmt::print("  {:<44} {:>9} {:>7}\n", std::filesystem::path(rec["file"].get<std::string>()).filename().string(),
                 rec["rows"].get<long>(), rec["tracks"].get<long>());
    }
    fmt::print("  map: {}/maps/{}.osm, lane groups: {}/maps/{}.preprocess.json\n", args.out, spec.name, args.out, spec.name);
  }
  fmt::print("  wall time {:.1f} s, {:.3g} vehicle-steps/s\n", r.wall_s, r.vehicle_steps / std::max(1e-9, r.wall_s));
  if (args.bench) {
    fmt::print("  bench: SUMO alone {:.1f} s ({:.3g} vehicle-steps/s), with recording {:.1f} s: ratio {:.2f}\n",
               baseline_wall_s, baseline_vehicle_steps / std::max(1e-9, baseline_wall_s), r.wall_s,
               r.wall_s / std::max(1e-9, baseline_wall_s));
  }
  return kExitOk;
}

}  // namespace

CommandRunner RegisterGenerate(CLI::App& app) {
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* cmd = app.add_subcommand("generate", "record a SUMO scenario in the INTERACTION layout (the embedded default data)");
  cmd->add_option("--scenario", args->scenario, "scenario JSON")->capture_default_str();
  cmd->add_option("--out,-o", args->out, "output root (maps/, recorded_trackfiles/)")->capture_default_str();
  cmd->add_option("--seed", args->seed, "seed of demand, drivers, noise and SUMO")->capture_default_str();
  cmd->add_option("--demand", args->demand, "demand level (multiplies every flow)")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--duration", args->recording_s, "length of each recording, s (default: scenario's)");
  cmd->add_option("--warmup", args->warmup_s, "simulated time before the first recording, s (default: scenario's)");
  cmd->add_option("--recordings", args->recordings, "number of recordings (default: scenario's)");
  cmd->add_option("--position-noise", args->position_noise_m,
                  "sd of the tracking noise of recorded positions, m (default: the scenario's tracking_noise; correlation time from it)")
      ->check(CLI::Range(0.0, 5.0));
  cmd->add_flag("--no-record", args->no_record, "run SUMO only, write no recordings (speed baseline)");
  cmd->add_flag("--bench", args->bench, "first run SUMO alone on the same scenario, then report the time ratio");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress output");
  cmd->get_option("--seed")->check(aida::cli_checks::Seed());
  cmd->get_option("--duration")->check(aida::cli_checks::FinitePositive());
  cmd->get_option("--warmup")->check(aida::cli_checks::FiniteIn(0));
  cmd->get_option("--position-noise")->check(aida::cli_checks::FiniteIn(0, 100));
  return [args] { return RunGenerate(*args); };
}

}  // namespace aida::cli
