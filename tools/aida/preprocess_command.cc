// `aida preprocess`: INTERACTION map + track files -> car-following dataset + summary.
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "command.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "core/error.h"
#include "core/hash.h"
#include "preprocess/preprocess.h"
#include "preprocess/recorded_leads.h"
#include "preprocess/trajectory_smoothing.h"
#include "common/cli_checks.h"
#include "core/code_version.h"

namespace aida::cli {
namespace {

namespace fs = std::filesystem;

struct PreprocessArgs {
  std::string interaction_root, scenario, map, config, out, summary, csv, smooth = "none";
  std::vector<std::string> tracks;
  double min_train_s = 5.0, min_split_test_s = 10.0, min_other_test_s = 5.0, max_lead_gap_m = 60.0;
  double train_fraction = 0.7;
  std::uint64_t seed = 0;
  bool no_merge_filter = false, quiet = false;
};

// Track files from files and directories (a directory contributes its vehicle_tracks_*.csv, sorted).
std::vector<fs::path> ExpandTrackPaths(const std::vector<std::string>& inputs) {
  std::vector<fs::path> files;
  for (const std::string& input : inputs) {
    const fs::path p(input);
    if (fs::is_directory(p)) {
      std::vector<fs::path> found;
      for (const auto& entry : fs::directory_iterator(p)) {
        const std::string name = entry.path().filename().string();
        if (entry.is_regular_file() && name.rfind("vehicle_tracks_", 0) == 0 && entry.path().extension() == ".csv") {
          found.push_back(entry.path());
        }
      }
      if (found.empty()) throw InputError({input, 0, "--tracks"}, "directory contains no vehicle_tracks_*.csv");
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(p)) {
      files.push_back(p);
    } else {
      throw InputError({input, 0, "--tracks"}, "no such file or directory");
    }
  }
  return files;
}

void PrintSummary(const nlohmann::json& s, const fs::path& out) {
  fmt::print("\nPreprocessing summary -> {}\n", out.string());
  fmt::print("  recordings {}, tracks {}, track gaps {}, frames {}, lanes {}\n", s["recordings"].get<long>(),
             s["tracks"].get<long>(), s["track_gaps"].get<long>(), s["frames"].get<long>(), s["lanes"].get<long>());
  fmt::print("  frames matched per lane:");
  for (const auto& [lane, n] : s["frames_by_lane"].items()) fmt::print(" {} {},", lane, n.get<long>());
  fmt::print("\n  lane changes {}, lead changes {}\n", s["lane_changes"].get<long>(), s["lead_changes"].get<long>());
  fmt::print("  {:<10} {:<6} {:>9} {:>9} {:>14}\n", "group", "split", "episodes", "steps", "mean length s");
  for (const auto& [group, splits] : s["by_group"].items()) {
    for (const auto& [split, g] : splits.items()) {
      fmt::print("  {:<10} {:<6} {:>9} {:>9} {:>14.1f}\n", group, split, g["episodes"].get<long>(),
                 g["steps"].get<long>(), g["mean_length_s"].get<double>());
    }
  }
  if (s.contains("split")) {
    const auto& sp = s["split"];
    fmt::print("  split of '{}' by vehicle: train {} vehicles / {} episodes, test {} vehicles / {} episodes; train share {:.3f} of episodes, {:.3f} of steps (target {:.2f})\n",
               sp["group"].get<std::string>(), sp["train"]["vehicles"].get<long>(), sp["train"]["episodes"].get<long>(),
               sp["test"]["vehicles"].get<long>(), sp["test"]["episodes"].get<long>(), sp["train_share_episodes"].get<double>(),
               sp["train_share_steps"].get<double>(), sp["target_train_fraction"].get<double>());
  }
  if (s["episodes"].get<long>() == 0) fmt::print("  (no episodes: see the dropped-frame reasons below)\n");
  fmt::print("  frames kept {}; dropped:", s["frames_kept"].get<long>());
  for (const auto& [reason, n] : s["frames_dropped"].items()) {
    if (n.get<long>() > 0) fmt::print(" {} {},", reason, n.get<long>());
  }
  fmt::print("\n");
  if (s.contains("smoothing")) {
    const auto& sm = s["smoothing"];
    fmt::print("  smoothing {}: |a| > 3 m/s^2 in {:.2f} % of track steps before, {:.2f} % after; |jerk| p50/p90/p99 {:.2f}/{:.2f}/{:.2f} -> "
               "{:.2f}/{:.2f}/{:.2f} m/s^3\n",
               sm["method"].get<std::string>(), 100 * sm["before"]["share_abs_accel_above_3_mps2"].get<double>(),
               100 * sm["after"]["share_abs_accel_above_3_mps2"].get<double>(), sm["before"]["abs_jerk_mps3"]["p50"].get<double>(),
               sm["before"]["abs_jerk_mps3"]["p90"].get<double>(), sm["before"]["abs_jerk_mps3"]["p99"].get<double>(),
               sm["after"]["abs_jerk_mps3"]["p50"].get<double>(), sm["after"]["abs_jerk_mps3"]["p90"].get<double>(),
               sm["after"]["abs_jerk_mps3"]["p99"].get<double>());
  }
  if (s.contains("recorded_lead_agreement")) {
    const auto& a = s["recorded_lead_agreement"];
    fmt::print("  lead detection against the recording's own leads: {:.1f} % of {} kept frames agree ({} another vehicle, {} none recorded)\n",
               100 * a["agreement"].get<double>(), a["frames_compared"].get<long>(), a["other_lead"].get<long>(),
               a["no_recorded_lead"].get<long>());
  }
  const auto& ranges = s["feature_ranges"];
  for (const auto& [name, r] : ranges.items()) {
    if (!r.is_null()) {
      fmt::print("  {:<16} min {:>9.3f}  mean {:>9.3f}  max {:>9.3f}\n", name, r["min"].get<double>(),
                 r["mean"].get<double>(), r["max"].get<double>());
    }
  }
}

int RunPreprocess(const PreprocessArgs& args) {
  RequireWritableFile(args.out, "--out");
  if (!args.summary.empty()) RequireWritableFile(args.summary, "--summary");
  if (!args.csv.empty()) RequireWritableFile(args.csv, "--csv");
  fs::path map_path = args.map;
  std::vector<std::string> track_inputs = args.tracks;
  if (!args.interaction_root.empty()) {
    if (args.scenario.empty()) throw InputError({"", 0, "--scenario"}, "--interaction-root needs --scenario");
    if (map_path.empty()) map_path = fs::path(args.interaction_root) / "maps" / (args.scenario + ".osm");
    if (track_inputs.empty()) track_inputs.push_back((fs::path(args.interaction_root) / "recorded_trackfiles" / args.scenario).string());
  }
  if (map_path.empty()) throw InputError({"", 0, "--map"}, "give --map (or --interaction-root and --scenario)");
  if (track_inputs.empty()) throw InputError({"", 0, "--tracks"}, "give --tracks (or --interaction-root and --scenario)");

  const preprocess::SmoothingSpec smoothing = preprocess::ParseSmoothingSpec(args.smooth, "--smooth");
  preprocess::LaneNetwork network(interaction::ReadLaneletMap(map_path));
  std::set<long> lanelet_ids;
  for (const auto& l : network.map().lanelets) lanelet_ids.insert(l.id);
  const std::string scenario = args.scenario.empty() ? map_path.stem().string() : args.scenario;
  preprocess::ScenarioConfig config;
  if (args.config.empty()) {
    config = preprocess::AllLaneletsDense(scenario, lanelet_ids);
    if (!args.quiet) fmt::print(stderr, "aida preprocess: no --config: every lanelet is in group 'dense'\n");
  } else {
    config = preprocess::ReadScenarioConfig(args.config);
    if (!config.scenario.empty() && !args.scenario.empty() && config.scenario != args.scenario) {
      throw InputError({args.config, 0, "scenario"}, "is '" + config.scenario + "' but --scenario is '" + args.scenario + "'");
    }
    for (const auto& [group, ids] : config.groups) {
      for (long id : ids) {
        if (!lanelet_ids.count(id)) {
          throw InputError({args.config, 0, "groups." + group}, "lanelet " + std::to_string(id) + " is not in map " + map_path.string());
        }
      }
    }
  }

  std::vector<preprocess::Recording> recordings;
  std::map<std::string, preprocess::RecordedLeads> recorded_leads;  // by recording, when a leads_*.csv is beside it
  nlohmann::json sources = nlohmann::json::array();
  std::map<std::string, std::string> seen;  // content hash -> first file: the same recording twice is refused
  for (const fs::path& file : ExpandTrackPaths(track_inputs)) {
    const std::string recording = file.parent_path().filename().string() + "/" + file.stem().string();
    const fs::path leads = preprocess::RecordedLeadsPath(file);
    if (fs::exists(leads)) recorded_leads[recording] = preprocess::ReadRecordedLeads(leads);
    const std::string text = ReadWholeFile(file);
    Fnv1a64 hash;
    hash.Update(text);
    if (const auto [it, added] = seen.emplace(hash.hex(), file.string()); !added) {
      throw InputError({file.string(), 0, "--tracks"}, "the same tracks as " + it->second + " (given twice, its episodes would be doubled)");
    }
    recordings.push_back({recording, interaction::ParseTrackCsv(text, file.string())});
    if (recordings.back().tracks.table.num_rows() == 0) throw InputError({file.string(), 2, ""}, "no track rows after the header");
    sources.push_back({{"path", file.string()}, {"fnv1a64", hash.hex()}, {"rows", recordings.back().tracks.table.num_rows()}});
  }

  // Smoothing before any derivative: positions, then velocities from them (preprocess/trajectory_smoothing.h).
  std::vector<const interaction::TrackFile*> files;
  for (const auto& r : recordings) files.push_back(&r.tracks);
  nlohmann::json smoothing_summary = {{"method", smoothing.Text()}, {"before", preprocess::KinematicsSummary(files)}};
  if (smoothing.kind == preprocess::SmoothingSpec::Kind::kNone) {
    smoothing_summary["after"] = smoothing_summary["before"];
  } else {
    for (auto& r : recordings) preprocess::SmoothTracks(r.tracks, smoothing);
    smoothing_summary["after"] = preprocess::KinematicsSummary(files);
  }

  preprocess::PreprocessOptions options;
  options.max_lead_gap_m = args.max_lead_gap_m;
  options.min_train_steps = static_cast<int>(std::lround(args.min_train_s * 10));
  options.min_split_test_steps = static_cast<int>(std::lround(args.min_split_test_s * 10));
  options.min_other_test_steps = static_cast<int>(std::lround(args.min_other_test_s * 10));
  options.train_fraction = args.train_fraction;
  options.seed = args.seed;
  options.merge_filter = !args.no_merge_filter;
  options.progress = !args.quiet;
  preprocess::PreprocessResult result = preprocess::Preprocess(network, config, recordings, options);
  result.summary["smoothing"] = smoothing_summary;
  if (const nlohmann::json agreement = preprocess::LeadAgreement(result.dataset, recorded_leads); !agreement.is_null()) {
    result.summary["recorded_lead_agreement"] = agreement;
  }

  nlohmann::json groups = nlohmann::json::object();
  for (const auto& [g, ids] : config.groups) groups[g] = ids;
  result.dataset.metadata = {
      {"code_version", aida::CodeVersion()},
      {"scenario", scenario},
      {"map", {{"path", map_path.string()}}},
      {"track_files", sources},
      {"config", {{"groups", groups}, {"split_group", config.split_group}}},
      {"options",
       {{"seed", options.seed}, {"max_lead_gap_m", options.max_lead_gap_m}, {"min_train_steps", options.min_train_steps},
        {"min_split_test_steps", options.min_split_test_steps}, {"min_other_test_steps", options.min_other_test_steps},
        {"train_fraction", options.train_fraction}, {"merge_filter", options.merge_filter}, {"smoothing", smoothing.Text()},
        {"merge_offset_m", options.merge_offset_m}, {"merge_head_tail_fraction", options.merge_head_tail_fraction}}},
      {"summary", result.summary}};

  const fs::path out(args.out);
  preprocess::WriteDataset(out, result.dataset);
  const fs::path summary_path = args.summary.empty() ? fs::path(out.string() + ".summary.json") : fs::path(args.summary);
  nlohmann::json summary_file = result.summary;
  summary_file["dataset"] = out.string();
  summary_file["dataset_hash"] = result.dataset.content_hash;
  WriteJsonFile(summary_path, summary_file);
  if (!args.csv.empty()) preprocess::WriteDatasetCsv(args.csv, result.dataset);
  PrintSummary(result.summary, out);
  fmt::print("  summary JSON -> {}\n", summary_path.string());
  return kExitOk;
}

}  // namespace

CommandRunner RegisterPreprocess(CLI::App& app) {
  auto args = std::make_shared<PreprocessArgs>();
  CLI::App* cmd = app.add_subcommand("preprocess", "INTERACTION tracks + lanelet2 map -> car-following dataset");
  cmd->add_option("--interaction-root", args->interaction_root, "INTERACTION layout root (maps/, recorded_trackfiles/)");
  cmd->add_option("--scenario", args->scenario, "scenario name under the root, e.g. DR_CHN_Merging_ZS");
  cmd->add_option("--map", args->map, "lanelet2 OSM map (overrides the root's)");
  cmd->add_option("--tracks", args->tracks, "track CSV files or directories of vehicle_tracks_*.csv");
  cmd->add_option("--config", args->config, "lane groups JSON (default: every lanelet in group 'dense')");
  cmd->add_option("--out,-o", args->out, "dataset file to write")->required();
  cmd->add_option("--summary", args->summary, "summary JSON (default: <out>.summary.json)");
  cmd->add_option("--csv", args->csv, "also export all episodes as one CSV");
  cmd->add_option("--seed", args->seed, "seed of the train/test split")->capture_default_str();
  cmd->add_option("--train-fraction", args->train_fraction, "train share of split-group episodes (whole vehicles per side)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--min-train-s", args->min_train_s, "minimum episode length, s")->capture_default_str();
  cmd->add_option("--min-dense-test-s", args->min_split_test_s, "minimum split-group test episode length, s")->capture_default_str();
  cmd->add_option("--min-sparse-test-s", args->min_other_test_s, "minimum held-out group episode length, s")->capture_default_str();
  cmd->add_option("--max-lead-gap", args->max_lead_gap_m, "lead search range, m")->capture_default_str();
  cmd->add_flag("--no-merge-filter", args->no_merge_filter, "keep merge/lane-change frames");
  cmd->add_option("--smooth", args->smooth,
                  "trajectory smoothing before differentiating: none | sema:T (Thiemann et al. 2008, T = 0.5 s) | savgol:W,P")
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", args->quiet, "no progress output");
  cmd->get_option("--seed")->check(aida::cli_checks::Seed());
  cmd->get_option("--min-train-s")->check(aida::cli_checks::FiniteIn(0));
  cmd->get_option("--min-dense-test-s")->check(aida::cli_checks::FiniteIn(0));
  cmd->get_option("--min-sparse-test-s")->check(aida::cli_checks::FiniteIn(0));
  cmd->get_option("--max-lead-gap")->check(aida::cli_checks::FiniteIn(0.1, 1000));
  return [args] { return RunPreprocess(*args); };
}

}  // namespace aida::cli
