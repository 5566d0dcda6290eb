// `aida-sumo study`: the mixed-traffic safety table of one SUMO scenario. For every model (NAME=FILE) x
// safety (none; envelope, assuming --envelope-braking; envelope-emergency, assuming emergencyDecel) x seed,
// an `aida-sumo run` of a --share of the passenger cars driven by the model, plus the same scenario without
// model cars (the baseline) per seed; each run a child process (libsumo allows one simulation per process),
// at most --jobs at once. A rerun reuses every run whose summary.json exists (written atomically by the
// run). Outputs in --out: runs/<name>_<safety>_seed<k>/ (each run's own outputs), study.csv (one row per
// run) and study.md (means over seeds), both printed as a table.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "command.h"
#include "common/job_pool.h"
#include "common/run_summary.h"
#include "core/atomic_file.h"
#include "core/code_version.h"
#include "core/error.h"
#include "core/json_file.h"
#include "common/cli_checks.h"

namespace aida::sumo_cli {
namespace {

namespace fs = std::filesystem;
using cli::ReadRunSummary;
using Row = cli::RunSummary;

// Interventions per agent-step by vType: "car_idm 2.98 %, car_krauss 0.68 %" for the table,
// "car_idm=0.0298 car_krauss=0.00677" for the CSV.
std::string RatesByType(const std::map<std::string, cli::InterventionTally>& by_type, bool percent) {
  std::string text;
  for (const auto& [type_id, t] : by_type) {
    if (!text.empty()) text += percent ? ", " : " ";
    text += percent ? fmt::format("{} {:.2f} %", type_id, 100 * t.rate()) : fmt::format("{}={:.6g}", type_id, t.rate());
  }
  return text;
}

struct StudyArgs {
  std::string config, out;
  std::vector<std::string> models, safety = {"none", "envelope"};
  std::string envelope_braking = "decel", free_road = "law", outside_support = "model";
  double share = 0.3, end_s = 900, envelope_margin_m = 0.5;
  int seeds = 1, first_seed = 1, jobs = 2;
  bool quiet = false;
};

struct Cell {
  std::string name, file, safety;  // name "none" with an empty file: the baseline
  int seed = 0;
  fs::path dir;
};

// A run of an earlier invocation by this same aida-sumo, with the same free-road and outside-support drivers
// (the directory names the other settings).
bool Reusable(const fs::path& summary, const StudyArgs& a) {
  if (!fs::exists(summary)) return false;
  try {
    const Row r = ReadRunSummary(summary);
    return r.free_road == a.free_road && r.outside_support_driver == a.outside_support && r.code_version == CodeVersion();
  } catch (const InputError&) {
    return false;  // an older aida-sumo's: run again
  }
}

std::string Number(double v, int decimals) { return std::isnan(v) ? "–" : fmt::format("{:.{}f}", v, decimals); }

int RunStudy(const StudyArgs& a) {
  RequireWritableDirectory(a.out, "--out");
  // Everything is checked before the first run starts.
  if (!fs::is_regular_file(a.config)) throw InputError({"-c", 0, a.config}, "SUMO configuration not found");
  if (!(a.share > 0 && a.share <= 1)) throw InputError({"--share", 0, ""}, "must be in (0, 1]");
  if (!(a.end_s > 0 && std::isfinite(a.end_s))) throw InputError({"--end", 0, ""}, "must be a positive simulation time");
  std::vector<std::pair<std::string, std::string>> models;
  std::set<std::string> names;
  for (const std::string& m : a.models) {
    const std::size_t eq = m.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == m.size()) throw InputError({"--model", 0, m}, "expected NAME=MODEL_FILE");
    const std::string name = m.substr(0, eq), file = m.substr(eq + 1);
    if (name == "none" || !names.insert(name).second) throw InputError({"--model", 0, m}, "model names must be unique and not 'none'");
    if (!fs::is_regular_file(file)) throw InputError({"--model", 0, m}, "model file not found: " + file);
    models.emplace_back(name, file);
  }
  if (models.empty()) throw InputError({"--model", 0, ""}, "give at least one NAME=MODEL_FILE");
  fs::create_directories(fs::path(a.out) / "runs");

  std::vector<Cell> cells;
  for (int k = 0; k < a.seeds; ++k) {
    const int seed = a.first_seed + k;
    cells.push_back({"none", "", "none", seed, fs::path(a.out) / "runs" / fmt::format("none_none_seed{}", seed)});
    for (const auto& [name, file] : models) {
      for (const std::string& safety : a.safety) {
        cells.push_back({name, file, safety, seed, fs::path(a.out) / "runs" / fmt::format("{}_{}_seed{}", name, safety, seed)});
      }
    }
  }
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::vector<cli::Job> jobs;
  for (const Cell& c : cells) {
    if (Reusable(c.dir / "summary.json", a)) continue;  // done by an earlier invocation
    std::vector<std::string> argv = {self, "run", "-q", "-c", a.config, "--seed", std::to_string(c.seed), "--end", fmt::format("{}", a.end_s),
                                     "--out", c.dir.string(), "--safety", c.safety == "none" ? "none" : "envelope",
                                     "--envelope-margin", fmt::format("{}", a.envelope_margin_m),
                                     "--envelope-braking", c.safety == "envelope-emergency" ? "emergency" : a.envelope_braking,
                                     "--free-road", a.free_road, "--outside-support", a.outside_support};
    if (!c.file.empty()) argv.insert(argv.end(), {"--share", fmt::format("{}", a.share), "--share-model", c.file});
    jobs.push_back({fmt::format("{} {} seed {}", c.name, c.safety, c.seed), {argv}, c.dir / "log.txt", nullptr});
  }
  fmt::print("aida-sumo study: {} runs ({} to do, {} reused), {} at a time; {} s of {} at {:.0f} % share\n", cells.size(), jobs.size(),
             cells.size() - jobs.size(), a.jobs, a.end_s, a.config, 100 * a.share);
  const std::vector<cli::JobOutcome> outcomes = cli::RunJobs(jobs, a.jobs, "study", !a.quiet);
  int failed = 0;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    if (outcomes[i].ok) continue;
    ++failed;
    fmt::print(stderr, "aida-sumo study: run '{}' failed (exit {}); see {}\n", outcomes[i].name, outcomes[i].exit_status, jobs[i].log.string());
  }
  if (failed > 0) return kExitFailure;

  // One row per run, then means over seeds per (model, safety).
  std::map<int, double> baseline_throughput;
  std::vector<Row> rows;
  for (const Cell& c : cells) {
    rows.push_back(ReadRunSummary(c.dir / "summary.json"));
    if (c.file.empty()) baseline_throughput[c.seed] = rows.back().throughput;
  }
  std::ostringstream csv;
  csv << "model,safety,seed,share,contacts,primary,secondary,cut_in,sumo,contacts_per_million_vehicle_km,primary_per_million_vehicle_km,"
         "intervention_rate,throughput_veh_per_h,throughput_vs_baseline,mean_speed_mps,model_headway_p10_s,model_headway_p50_s,"
         "model_headway_p90_s,sumo_headway_p50_s,bounded_share,free_road_share,above_envelope_model,above_envelope_sumo,outside_support,"
         "intervention_rate_by_vtype\n";
  std::map<std::pair<std::string, std::string>, std::vector<std::pair<Row, double>>> groups;
  std::vector<std::pair<std::string, std::string>> order;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Cell& c = cells[i];
    const Row& r = rows[i];
    const double baseline = baseline_throughput.at(c.seed);
    const double relative = baseline > 0 ? r.throughput / baseline : std::nan("");  // no arrivals yet: undefined
    // Undefined values (no arrivals, no model cars with a leader) are empty fields.
    const auto f = [](double v) { return std::isnan(v) ? std::string() : fmt::format("{:.6g}", v); };
    csv << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", c.name, c.safety, c.seed, c.file.empty() ? 0.0 : a.share,
                       f(r.contacts), f(r.primary), f(r.secondary), f(r.cut_in), f(r.sumo), f(r.per_mvkm), f(r.per_mvkm_primary),
                       f(r.intervention_rate), f(r.throughput), f(relative), f(r.speed), f(r.headway_p10), f(r.headway_p50), f(r.headway_p90),
                       f(r.sumo_headway_p50), f(r.bounded), f(c.file.empty() ? std::nan("") : r.free_road_share), f(r.above_envelope_model),
                       f(r.above_envelope_sumo), f(r.outside_support_share), c.safety == "none" ? std::string() : RatesByType(r.envelope_by_vtype, false));
    const auto key = std::make_pair(c.name, c.safety);
    if (!groups.count(key)) order.push_back(key);
    groups[key].emplace_back(r, relative);
  }
  std::ostringstream md;
  md << fmt::format("Mixed traffic on `{}`: {} s, {:.0f} % of the passenger cars model-driven, {} seed(s) from {} (means over seeds; throughput against the no-model run of each seed with its range over seeds). "
                    "Contacts by class (plugin/sumo/contacts.h): primary = a model car ran into its leader; secondary = a SUMO driver "
                    "struck a model car that braked harder than its decel; cut-in = a lane change or merge put them into contact (the struck vehicle was faster, or came in ahead of a model car inside its minGap or in the contact's step); "
                    "sumo = the rest. Time headways (gap / speed, 1 Hz, moving cars with a leader within 60 m: car following as the training data define it): model-driven cars, p10/p50/p90; SUMO's drivers' median beside. Free-road law: the share of the model cars' steps with no leader within 60 m, driven by IDM's free-road term (--free-road {}). Envelope interventions: per agent-step, with the rate in each vType beside (the envelope assumes the vType's braking). Above the envelope: the share of the drivers' own next speeds (1 Hz sample, with or without the envelope) above the envelope's safe speed (with the row's braking assumption, --envelope-braking {} but emergencyDecel for envelope-emergency; model-driven cars / SUMO's drivers): what the same condition would have replaced. Outside the demonstrations: the share of the model cars' car-following steps (a leader within 60 m, not the free-road law's) with a feature outside the training steps' 0.1-99.9 % range (each run's summary.json has it per feature); there the {} drove (--outside-support; IDM cars always drive themselves).\n\n",
                    a.config, a.end_s, 100 * a.share, a.seeds, a.first_seed, a.free_road, a.envelope_braking,
                    a.outside_support == "law" ? "free-road law (IDM behind the leader)" : "model");
  md << "| model | safety | contacts | primary | secondary | cut-in | sumo | per 10^6 veh-km | envelope interventions | throughput veh/h "
        "| vs no models | mean speed m/s | headway s (model) | headway p50 s (SUMO) | free-road law | above the envelope (model / SUMO) | outside the demonstrations |\n"
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& key : order) {
    const auto& g = groups[key];
    const auto mean = [&](double Row::*f) {
      double s = 0;
      for (const auto& [r, rel] : g) s += r.*f;
      return s / static_cast<double>(g.size());
    };
    // Throughput against the no-model run of the same seed: the mean, and the range over seeds beside it
    // (measured on the default scenario, 3 seeds: single runs spread by up to 20 points).
    double relative = 0, lowest = HUGE_VAL, highest = -HUGE_VAL;
    for (const auto& [r, rel] : g) {
      relative += rel / static_cast<double>(g.size());
      lowest = std::min(lowest, rel);
      highest = std::max(highest, rel);
    }
    // The envelope judges each car by its vType's braking, so its rate is given per vType too (pooled over seeds).
    std::map<std::string, cli::InterventionTally> by_type;
    for (const auto& [r, rel] : g) {
      for (const auto& [type_id, t] : r.envelope_by_vtype) by_type[type_id] += t;
    }
    const std::string relative_text =
        Number(100 * relative, 1) + " %" + (g.size() > 1 ? " (" + Number(100 * lowest, 1) + "-" + Number(100 * highest, 1) + ")" : std::string());
    md << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}/{}/{} | {} | {} | {} / {} | {} |\n", key.first, key.first == "none" ? "-" : key.second,
                      Number(mean(&Row::contacts), 1), Number(mean(&Row::primary), 1), Number(mean(&Row::secondary), 1), Number(mean(&Row::cut_in), 1),
                      Number(mean(&Row::sumo), 1), Number(mean(&Row::per_mvkm), 0),
                      key.second != "none" ? Number(100 * mean(&Row::intervention_rate), 2) + " %" + (by_type.size() > 1 ? " (" + RatesByType(by_type, true) + ")" : "")
                                           : std::string("-"),
                      Number(mean(&Row::throughput), 0), relative_text, Number(mean(&Row::speed), 2),
                      Number(mean(&Row::headway_p10), 2), Number(mean(&Row::headway_p50), 2), Number(mean(&Row::headway_p90), 2),
                      Number(mean(&Row::sumo_headway_p50), 2),
                      key.first == "none" ? std::string("-") : Number(100 * mean(&Row::free_road_share), 1) + " %",
                      key.first == "none" ? std::string("-") : Number(100 * mean(&Row::above_envelope_model), 2) + " %",
                      Number(100 * mean(&Row::above_envelope_sumo), 2) + " %",
                      key.first == "none" || std::isnan(mean(&Row::outside_support_share)) ? std::string("-") : Number(100 * mean(&Row::outside_support_share), 2) + " %");
  }
  WriteFileAtomically(fs::path(a.out) / "study.csv", [&](std::ostream& os) { os << csv.str(); });
  WriteFileAtomically(fs::path(a.out) / "study.md", [&](std::ostream& os) { os << md.str(); });
  fmt::print("{}", md.str());
  fmt::print("  -> {}/{{study.md, study.csv, runs/}}\n", a.out);
  return kExitOk;
}

}  // namespace

CommandRunner RegisterStudy(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand("study", "the mixed-traffic safety table: models x {no envelope, envelope} x seeds, against no model cars");
  cmd->add_option("-c,--config", a->config, "SUMO configuration (.sumocfg)")->required();
  cmd->add_option("--model", a->models, "NAME=MODEL_FILE (repeatable)")->required();
  cmd->add_option("--share", a->share, "share of the passenger cars driven by the model")->capture_default_str();
  cmd->add_option("--safety", a->safety,
                  "safety settings to run: none, envelope (assuming --envelope-braking), envelope-emergency (assuming emergencyDecel)")
      ->check(CLI::IsMember({"none", "envelope", "envelope-emergency"}))
      ->capture_default_str();
  cmd->add_option("--envelope-margin", a->envelope_margin_m, "the envelope's standstill margin, m")->check(CLI::Range(0.0, 10.0))->capture_default_str();
  cmd->add_option("--envelope-braking", a->envelope_braking, "the envelope's braking assumption: decel or emergency")
      ->check(CLI::IsMember({"decel", "emergency"}))
      ->capture_default_str();
  cmd->add_option("--free-road", a->free_road, "who drives a BC or AIDA car with no leader within 60 m: law or model (aida-sumo run --free-road)")
      ->check(CLI::IsMember({"law", "model"}))
      ->capture_default_str();
  cmd->add_option("--outside-support", a->outside_support,
                  "who drives a BC or AIDA car outside its training support: model or law (aida-sumo run --outside-support)")
      ->check(CLI::IsMember({"law", "model"}))
      ->capture_default_str();
  cmd->add_option("--seeds", a->seeds, "seeds per setting")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--first-seed", a->first_seed, "first SUMO/agent seed")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--end", a->end_s, "simulated time of each run, s")->capture_default_str();
  cmd->add_option("--jobs,-j", a->jobs, "runs at once")->check(CLI::Range(1, 256))->capture_default_str();
  cmd->add_option("--out,-o", a->out, "output directory")->required();
  cmd->add_flag("--quiet,-q", a->quiet, "no progress output");
  cmd->get_option("--share")->check(aida::cli_checks::FiniteIn(0, 1));
  cmd->get_option("--end")->check(aida::cli_checks::FinitePositive());
  return [a] { return RunStudy(*a); };
}

}  // namespace aida::sumo_cli
