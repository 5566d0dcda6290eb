// `aida sweep --spec sweep.json --out DIR [--executor local|slurm]`: a grid of training runs (datasets x
// models x seeds x any `aida train` options, each trained and evaluated offline and online as in `aida
// paper`; an option under a model's name is an axis of that model only) and of SUMO runs (scenarios x models x shares x seeds x any `aida-sumo run` options), run as
// planned jobs (common/job_plan.h) locally or as Slurm arrays, then one results table (results.csv in long
// form, results.md averaged over seeds) and a figure per swept parameter. The spec is checked whole before
// any work: an unknown key, an empty axis, a missing file is an error naming the key.
//   {"datasets": {"default": "ds.aidads"}, "models": ["aida", "bc-mlp"], "seeds": 3,
//    "train": {"--epochs": [200, 500], "aida": {"--lambda": [0.2, 1.0]}}, "evaluate": {"episodes": 100, "samples": 30},
//    "sumo": {"scenarios": ["traffic.sumocfg"], "models": {"aida": "aida.json"}, "shares": [0.1, 0.3],
//             "seeds": [1, 2], "end": 900, "options": {"--safety": ["none", "envelope"]}}}
// Layout: <out>/discretisation/<dataset>/, runs/<dataset>/<model>/<parameters>/seed<k>/,
// sumo/<scenario>/<model>/share<s>/<options>/seed<k>/, results.csv, results.md, figures/.
#include <fmt/core.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "command.h"
#include "common/cli_checks.h"
#include "common/job_plan.h"
#include "common/run_summary.h"
#include "common/slurm.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/hash.h"
#include "core/json_file.h"
#include "core/number_text.h"
#include "evaluation/statistics.h"
#include "paper_figures.h"
#include "paper_report.h"
#include "paper_results.h"
#include "paper_variants.h"
#include "preprocess/dataset.h"
#include "core/code_version.h"

namespace aida::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct SweepArgs {
  std::string spec, out;
  ExecutorArgs run;
  int jobs = 0;
  bool quiet = false;
};

// A grid axis: an option and its values as they go on the command line, for every model or one.
struct Axis {
  std::string option;
  std::vector<std::string> values;
  std::string model;  // empty: every model of the grid
};

struct TrainSpec {
  std::map<std::string, fs::path> datasets;  // name -> file
  std::vector<std::string> models;
  std::vector<int> seeds;
  std::vector<Axis> axes;
  int episodes = 100, samples = 30;
};

struct SumoSpec {
  std::map<std::string, fs::path> scenarios, models;  // name -> configuration / model file
  std::vector<std::string> shares;
  std::vector<int> seeds;
  std::string end_s = "900";
  std::vector<Axis> axes;
};

struct Spec {
  std::optional<TrainSpec> train;
  std::optional<SumoSpec> sumo;
  std::string aida_sumo;  // program path
};

// --- the spec, checked whole -------------------------------------------------------------------------

class SpecReader {
 public:
  explicit SpecReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const { throw InputError({file_, 0, key}, what); }

  void OnlyKeys(const json& j, const std::string& where, const std::set<std::string>& allowed) const {
    if (!j.is_object()) Fail(where, "must be an object");
    for (const auto& [key, value] : j.items()) {
      if (!allowed.count(key)) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(Join(where, key), "unknown key (expected one of: " + list + ")");
      }
    }
  }

  static std::string Join(const std::string& where, const std::string& key) { return where.empty() ? key : where + "." + key; }

  // A scalar as command-line text.
  std::string Scalar(const json& v, const std::string& key) const {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number_integer()) return std::to_string(v.get<long long>());
    if (v.is_number()) {
      const double d = v.get<double>();
      if (!std::isfinite(d)) Fail(key, "not a finite number");
      return fmt::format("{}", d);
    }
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    Fail(key, "must be a number or a string");
  }

  std::vector<std::string> Values(const json& j, const std::string& key) const {
    if (!j.is_array()) Fail(key, "must be a list of values");
    if (j.empty()) Fail(key, "is an empty axis (give at least one value)");
    std::vector<std::string> values;
    for (const json& v : j) values.push_back(Scalar(v, key));
    if (std::set<std::string>(values.begin(), values.end()).size() != values.size()) Fail(key, "lists a value twice");
    return values;
  }

  std::vector<int> Seeds(const json& j, const std::string& key) const {
    std::vector<int> seeds;
    if (j.is_number_integer()) {
      const long long n = j.get<long long>();
      if (n < 1 || n > 1000) Fail(key, "a seed count must be in 1..1000");
      for (int s = 0; s < n; ++s) seeds.push_back(s);
      return seeds;
    }
    for (const std::string& v : Values(j, key)) {
      if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos || v.size() > 9) Fail(key, "'" + v + "' is not a seed (0, 1, ...)");
      seeds.push_back(std::stoi(v));
    }
    return seeds;
  }

  fs::path ExistingFile(const json& j, const std::string& key, const fs::path& base) const {
    if (!j.is_string() || j.get<std::string>().empty()) Fail(key, "must be a file path");
    fs::path p = j.get<std::string>();
    if (p.is_relative()) p = base / p;
    if (!fs::is_regular_file(p)) Fail(key, p.string() + ": no such file");
    return fs::absolute(p).lexically_normal();
  }

  std::map<std::string, fs::path> NamedFiles(const json& j, const std::string& key, const fs::path& base) const {
    std::map<std::string, fs::path> files;
    if (j.is_array()) {
      if (j.empty()) Fail(key, "is empty");
      for (std::size_t i = 0; i < j.size(); ++i) {
        const fs::path p = ExistingFile(j[i], fmt::format("{}[{}]", key, i), base);
        if (!files.emplace(p.stem().string(), p).second) Fail(key, "two files named " + p.stem().string() + " (name them: {\"name\": path})");
      }
    } else if (j.is_object()) {
      if (j.empty()) Fail(key, "is empty");
      for (const auto& [name, path] : j.items()) {
        if (name.empty() || name.find_first_of("/ \t") != std::string::npos) Fail(Join(key, name), "names must be non-empty, without '/' or spaces");
        files[name] = ExistingFile(path, Join(key, name), base);
      }
    } else {
      Fail(key, "must be a list of paths or an object {name: path}");
    }
    return files;
  }

  std::vector<Axis> Axes(const json& j, const std::string& key, const std::set<std::string>& managed) const {
    std::vector<Axis> axes;
    if (!j.is_object()) Fail(key, "must be an object {\"--option\": [values]}");
    for (const auto& [option, values] : j.items()) {
      if (option.rfind("--", 0) != 0 || option.size() < 3) Fail(Join(key, option), "options are written with their dashes, e.g. \"--lambda\"");
      if (managed.count(option)) Fail(Join(key, option), "is set by the sweep itself");
      axes.push_back({option, Values(values, Join(key, option)), ""});
    }
    return axes;
  }

  int PositiveInt(const json& j, const std::string& key) const {
    if (!j.is_number_integer() || j.get<long long>() < 1 || j.get<long long>() > 1000000) Fail(key, "must be a whole number >= 1");
    return static_cast<int>(j.get<long long>());
  }

 private:
  std::string file_;
};

Spec ReadSpec(const std::string& file, const std::string& aida) {
  const SpecReader r(file);
  const json j = ReadJsonFile(file);
  const fs::path base = fs::absolute(file).parent_path();
  r.OnlyKeys(j, "", {"datasets", "models", "seeds", "train", "evaluate", "sumo", "aida_sumo"});
  Spec spec;
  if (j.contains("datasets") || j.contains("models")) {
    TrainSpec t;
    if (!j.contains("datasets")) r.Fail("datasets", "missing (the training grid needs datasets and models)");
    if (!j.contains("models")) r.Fail("models", "missing (the training grid needs datasets and models)");
    t.datasets = r.NamedFiles(j["datasets"], "datasets", base);
    for (const std::string& m : r.Values(j["models"], "models")) {
      if (std::find(paper::kProtocolModels.begin(), paper::kProtocolModels.end(), m) == paper::kProtocolModels.end()) {
        r.Fail("models", "'" + m + "' is not a model type (idm, bc-mlp, bc-rnn, aida)");
      }
      t.models.push_back(m);
    }
    t.seeds = j.contains("seeds") ? r.Seeds(j["seeds"], "seeds") : std::vector<int>{0};
    if (j.contains("train")) {
      // {"--option": [values]} for every model, {"<model>": {"--option": [values]}} for one.
      const std::set<std::string> managed = {"--model", "--data", "--discretisation", "--seed", "--out", "-q", "--quiet"};
      if (!j["train"].is_object()) r.Fail("train", "must be an object {\"--option\": [values], \"<model>\": {...}}");
      json global = json::object();
      for (const auto& [key, value] : j["train"].items()) {
        if (key.rfind("--", 0) == 0) global[key] = value;
      }
      t.axes = r.Axes(global, "train", managed);
      for (const auto& [key, value] : j["train"].items()) {
        if (key.rfind("--", 0) == 0) continue;
        if (std::find(t.models.begin(), t.models.end(), key) == t.models.end()) {
          r.Fail("train." + key, "neither an option (\"--name\") nor one of the sweep's models");
        }
        for (Axis axis : r.Axes(value, "train." + key, managed)) {
          if (global.contains(axis.option)) r.Fail("train." + key + "." + axis.option, "is also an axis of every model");
          axis.model = key;
          t.axes.push_back(std::move(axis));
        }
      }
    }
    if (j.contains("evaluate")) {
      r.OnlyKeys(j["evaluate"], "evaluate", {"episodes", "samples"});
      if (j["evaluate"].contains("episodes")) t.episodes = r.PositiveInt(j["evaluate"]["episodes"], "evaluate.episodes");
      if (j["evaluate"].contains("samples")) t.samples = r.PositiveInt(j["evaluate"]["samples"], "evaluate.samples");
    }
    spec.train = t;
  } else {
    for (const char* key : {"seeds", "train", "evaluate"}) {
      if (j.contains(key)) r.Fail(key, "belongs to the training grid, which needs datasets and models");
    }
  }
  if (j.contains("sumo")) {
    const json& s = j["sumo"];
    r.OnlyKeys(s, "sumo", {"scenarios", "models", "shares", "seeds", "end", "options"});
    for (const char* key : {"scenarios", "models", "shares"}) {
      if (!s.contains(key)) r.Fail(std::string("sumo.") + key, "missing");
    }
    SumoSpec u;
    u.scenarios = r.NamedFiles(s["scenarios"], "sumo.scenarios", base);
    u.models = r.NamedFiles(s["models"], "sumo.models", base);
    u.shares = r.Values(s["shares"], "sumo.shares");
    for (const std::string& share : u.shares) {
      const std::optional<double> v = ParseFiniteNumber(share);
      if (!v || !(*v > 0 && *v <= 1)) r.Fail("sumo.shares", "'" + share + "' is not a share in (0, 1]");
    }
    u.seeds = s.contains("seeds") ? r.Seeds(s["seeds"], "sumo.seeds") : std::vector<int>{1};
    if (s.contains("end")) {
      if (!s["end"].is_number() || !(s["end"].get<double>() > 0) || !std::isfinite(s["end"].get<double>())) r.Fail("sumo.end", "must be a time > 0 s");
      u.end_s = r.Scalar(s["end"], "sumo.end");
    }
    if (s.contains("options")) {
      u.axes = r.Axes(s["options"], "sumo.options", {"-c", "--config", "--share", "--share-model", "--seed", "--end", "--out", "-q", "--quiet", "--gui"});
    }
    spec.sumo = u;
  }
  if (!spec.train && !spec.sumo) r.Fail("", "has neither a training grid (datasets, models) nor a sumo grid");
  if (spec.sumo) {
    // aida-sumo beside this aida (the build tree's and the install's layout), or as the spec says.
    const fs::path self = fs::path(aida).parent_path();
    spec.aida_sumo = j.contains("aida_sumo") ? r.ExistingFile(j["aida_sumo"], "aida_sumo", base).string() : "";
    for (const fs::path& candidate : {self / "aida-sumo", self.parent_path() / "aida-sumo" / "aida-sumo"}) {
      if (spec.aida_sumo.empty() && fs::is_regular_file(candidate)) spec.aida_sumo = candidate.string();
    }
    if (spec.aida_sumo.empty()) r.Fail("aida_sumo", "the aida-sumo program is not beside " + aida + "; give its path");
  }
  return spec;
}

// --- the grid ------------------------------------------------------------------------------------------

// Every combination of the values of the axes that apply to `model` (all of them for an empty model), the
// first axis slowest; an axis of another model gets the empty value, which is not passed on.
std::vector<std::vector<std::string>> Combinations(const std::vector<Axis>& axes, const std::string& model = "") {
  std::vector<std::vector<std::string>> out = {{}};
  for (const Axis& axis : axes) {
    const bool applies = axis.model.empty() || model.empty() || axis.model == model;
    std::vector<std::vector<std::string>> next;
    for (const auto& prefix : out) {
      for (const std::string& v : applies ? axis.values : std::vector<std::string>{""}) {
        next.push_back(prefix);
        next.back().push_back(v);
      }
    }
    out = std::move(next);
  }
  return out;
}

// A folder name for one combination: "lambda=0.2,epochs=50", or "default" without axes.
std::string Tag(const std::vector<Axis>& axes, const std::vector<std::string>& values) {
  std::string tag;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    if (!values[i].empty()) tag += fmt::format("{}{}={}", tag.empty() ? "" : ",", axes[i].option.substr(2), values[i]);
  }
  for (char& c : tag) {
    if (c == '/' || c == ' ' || c == '\t') c = '_';
  }
  return tag.empty() ? "default" : tag;
}

// A tag as one CSV field: its parameters separated by ';'.
std::string CsvParameters(std::string tag) {
  std::replace(tag.begin(), tag.end(), ',', ';');
  return tag;
}

struct TrainCell {
  std::string dataset, model;
  std::vector<std::string> values;  // one per train axis
  int seed = 0;
  fs::path dir, model_file;
};

struct SumoCell {
  std::string scenario, model, share;
  std::vector<std::string> values;  // one per sumo option axis
  int seed = 0;
  fs::path dir;
};

std::string FileHash(const fs::path& file) {
  Fnv1a64 h;
  h.Update(ReadWholeFile(file));
  return h.hex();
}

struct Grid {
  std::vector<PlannedJob> fits, jobs;
  std::vector<TrainCell> train;
  std::vector<SumoCell> sumo;
};

Grid PlanGrid(const Spec& spec, const fs::path& out, const std::string& aida) {
  Grid g;
  if (spec.train) {
    const TrainSpec& t = *spec.train;
    for (const auto& [name, file] : t.datasets) {
      const preprocess::Dataset dataset = preprocess::ReadDataset(file.string());
      const fs::path disc_dir = out / "discretisation" / name, disc = disc_dir / "discretisation.json";
      g.fits.push_back(Plan("discretisation " + name, {{aida, "discretise", "--data", file.string(), "--out", disc.string(), "--seed", "0"}},
                            disc_dir, dataset.content_hash, aida::CodeVersion()));
      for (const std::string& model : t.models) {
        for (const auto& values : Combinations(t.axes, model)) {
          for (int seed : t.seeds) {
            TrainCell c{name, model, values, seed, out / "runs" / name / model / Tag(t.axes, values) / fmt::format("seed{}", seed), {}};
            c.model_file = c.dir / fmt::format("{}-seed{}.json", model, seed);
            std::vector<std::string> train_args;
            for (std::size_t i = 0; i < t.axes.size(); ++i) {
              if (!values[i].empty()) train_args.insert(train_args.end(), {t.axes[i].option, values[i]});
            }
            const auto commands = paper::SeedRunCommands({aida, model, file.string(), disc.string(), seed, c.model_file.string(), c.dir.string(),
                                                          train_args, t.samples, t.episodes});
            g.jobs.push_back(Plan(fmt::format("{} {} {} seed {}", name, model, Tag(t.axes, values), seed), commands, c.dir,
                                  dataset.content_hash, aida::CodeVersion()));
            g.train.push_back(std::move(c));
          }
        }
      }
    }
  }
  if (spec.sumo) {
    const SumoSpec& s = *spec.sumo;
    for (const auto& [scenario_name, scenario] : s.scenarios) {
      for (const auto& [model, file] : s.models) {
        const std::string inputs = FileHash(scenario) + "/" + FileHash(file);
        for (const std::string& share : s.shares) {
          for (const auto& values : Combinations(s.axes)) {
            for (int seed : s.seeds) {
              SumoCell c{scenario_name, model, share, values, seed,
                         out / "sumo" / scenario_name / model / ("share" + share) / Tag(s.axes, values) / fmt::format("seed{}", seed)};
              std::vector<std::string> run = {spec.aida_sumo, "run", "-q", "-c", scenario.string(), "--share", share, "--share-model", file.string(),
                                              "--seed", std::to_string(seed), "--end", s.end_s, "--out", c.dir.string()};
              for (std::size_t i = 0; i < s.axes.size(); ++i) run.insert(run.end(), {s.axes[i].option, values[i]});
              g.jobs.push_back(Plan(fmt::format("sumo {} {} share {} {} seed {}", c.scenario, model, share, Tag(s.axes, values), seed), {run}, c.dir,
                                    inputs, aida::CodeVersion()));
              g.sumo.push_back(std::move(c));
            }
          }
        }
      }
    }
  }
  return g;
}

// --- results -------------------------------------------------------------------------------------------

const std::vector<paper::Metric> kTrainMetrics = {paper::Metric::kMaeIqm, paper::Metric::kAdeIqm, paper::Metric::kCollisionRate};

const std::vector<std::pair<std::string, double RunSummary::*>> kSumoMetrics = {
    {"contacts", &RunSummary::contacts},      {"primary_contacts", &RunSummary::primary}, {"throughput_veh_per_h", &RunSummary::throughput},
    {"mean_speed_mps", &RunSummary::speed},   {"intervention_rate", &RunSummary::intervention_rate}};

// Figures of one swept parameter: the metric's mean (over seeds and the other axes' values) per value,
// one line per `series` key. Numbers on x when every value is a number, else the values as labels.
paper::Figure ParameterFigure(const fs::path& dir, const std::string& name, const std::string& title, const std::string& option,
                              const std::vector<std::string>& values, const std::string& y_label,
                              const std::map<std::string, std::map<std::string, std::vector<double>>>& by_series_value) {
  const bool numeric = std::all_of(values.begin(), values.end(), [](const std::string& v) { return ParseFiniteNumber(v).has_value(); });
  std::vector<std::pair<double, std::string>> tics;
  std::vector<paper::Series> series;
  for (const auto& [key, by_value] : by_series_value) {
    paper::Series s{key, {}};
    for (std::size_t i = 0; i < values.size(); ++i) {
      const auto it = by_value.find(values[i]);
      if (it == by_value.end()) continue;
      s.points.push_back({numeric ? *ParseFiniteNumber(values[i]) : static_cast<double>(i), evaluation::Mean(it->second)});
    }
    std::sort(s.points.begin(), s.points.end());
    series.push_back(std::move(s));
  }
  if (!numeric) {
    for (std::size_t i = 0; i < values.size(); ++i) tics.push_back({static_cast<double>(i), values[i]});
  }
  return paper::LineChart(dir, name, title, option, y_label, series, tics,
                          fmt::format("mean over seeds and the other swept values, per value of {}", option));
}

int WriteResults(const Spec& spec, const Grid& g, const fs::path& out, int parallel, double wall_s, const Execution& e) {
  std::string csv = "kind,where,model,parameters,seed,group,metric,value\n";
  std::string md = "# aida sweep\n\n";
  std::vector<paper::Figure> figures;
  const fs::path figures_dir = out / "figures";
  if (spec.train) {
    const TrainSpec& t = *spec.train;
    // cell key (dataset, model, tag) -> group -> metric -> per-seed values
    std::map<std::tuple<std::string, std::string, std::string>, std::map<std::string, std::map<paper::Metric, std::vector<double>>>> cells;
    // axis -> metric -> group -> "model (dataset)" -> value -> values
    std::map<std::size_t, std::map<paper::Metric, std::map<std::string, std::map<std::string, std::map<std::string, std::vector<double>>>>>> by_axis;
    std::set<std::string> groups;
    for (const TrainCell& c : g.train) {
      const paper::SeedRun run = paper::LoadSeedRun(c.dir, c.model_file, c.model, c.seed, 0.0);
      const std::string tag = Tag(t.axes, c.values);
      for (const auto& [group, metrics] : run.groups) {
        groups.insert(group);
        for (paper::Metric m : kTrainMetrics) {
          const auto it = metrics.values.find(m);
          const double v = it == metrics.values.end() ? std::nan("") : it->second;
          csv += fmt::format("train,{},{},{},{},{},{},{}\n", c.dataset, c.model, CsvParameters(tag), c.seed, group, paper::MetricKey(m), v);
          cells[{c.dataset, c.model, tag}][group][m].push_back(v);
          for (std::size_t a = 0; a < t.axes.size(); ++a) {
            if (c.values[a].empty()) continue;  // an axis of another model
            by_axis[a][m][group][fmt::format("{} ({})", paper::DisplayName(c.model), c.dataset)][c.values[a]].push_back(v);
          }
        }
      }
    }
    md += fmt::format("## Training runs\n\n{} run(s): {} dataset(s) x {} model(s) x their parameter combinations x {} seed(s); mean ± sd over seeds.\n\n",
                      g.train.size(), t.datasets.size(), t.models.size(), t.seeds.size());
    md += "| dataset | model | parameters | group | MAE IQM (m/s²) | ADE IQM (m) | collisions % |\n|---|---|---|---|---:|---:|---:|\n";
    for (const auto& [key, by_group] : cells) {
      for (const auto& [group, m] : by_group) {
        md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", std::get<0>(key), paper::DisplayName(std::get<1>(key)), std::get<2>(key), group,
                          paper::MeanSd(m.at(paper::Metric::kMaeIqm), 3), paper::MeanSd(m.at(paper::Metric::kAdeIqm), 2),
                          paper::MeanSd(m.at(paper::Metric::kCollisionRate), 1));
      }
    }
    md += "\n";
    for (std::size_t a = 0; a < t.axes.size(); ++a) {
      if (t.axes[a].values.size() < 2) continue;
      for (paper::Metric m : {paper::Metric::kMaeIqm, paper::Metric::kAdeIqm}) {
        for (const std::string& group : groups) {
          const std::string name = fmt::format("train_{}_{}_{}", t.axes[a].option.substr(2), paper::MetricKey(m), group);
          figures.push_back(ParameterFigure(figures_dir, name, fmt::format("{} ({}) against {}", paper::MetricLabel(m), group, t.axes[a].option),
                                            t.axes[a].option, t.axes[a].values, paper::MetricLabel(m), by_axis[a][m][group]));
        }
      }
    }
  }
  if (spec.sumo) {
    const SumoSpec& s = *spec.sumo;
    std::map<std::tuple<std::string, std::string, std::string, std::string>, std::map<std::string, std::vector<double>>> cells;
    // axis (0: share, 1..: options) -> metric -> "model (scenario)" -> value -> values
    std::map<std::size_t, std::map<std::string, std::map<std::string, std::map<std::string, std::vector<double>>>>> by_axis;
    for (const SumoCell& c : g.sumo) {
      const RunSummary r = ReadRunSummary(c.dir / "summary.json");
      const std::string tag = Tag(s.axes, c.values);
      for (const auto& [metric, member] : kSumoMetrics) {
        csv += fmt::format("sumo,{},{},share={};{},{},,{},{}\n", c.scenario, c.model, c.share, CsvParameters(tag), c.seed, metric, r.*member);
        cells[{c.scenario, c.model, c.share, tag}][metric].push_back(r.*member);
        const std::string series = fmt::format("{} ({})", c.model, c.scenario);
        by_axis[0][metric][series][c.share].push_back(r.*member);
        for (std::size_t a = 0; a < s.axes.size(); ++a) by_axis[a + 1][metric][series][c.values[a]].push_back(r.*member);
      }
    }
    md += fmt::format("## SUMO runs\n\n{} scenario(s) x {} model(s) x {} share(s) x {} option combination(s) x {} seed(s), {} s each; mean ± sd over seeds.\n\n",
                      s.scenarios.size(), s.models.size(), s.shares.size(), Combinations(s.axes).size(), s.seeds.size(), s.end_s);
    md += "| scenario | model | share | options | contacts | primary | throughput veh/h | mean speed m/s | interventions % |\n"
          "|---|---|---:|---|---:|---:|---:|---:|---:|\n";
    for (const auto& [key, m] : cells) {
      std::vector<double> percent = m.at("intervention_rate");
      for (double& p : percent) p *= 100;
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", std::get<0>(key), std::get<1>(key), std::get<2>(key), std::get<3>(key),
                        paper::MeanSd(m.at("contacts"), 1), paper::MeanSd(m.at("primary_contacts"), 1), paper::MeanSd(m.at("throughput_veh_per_h"), 0),
                        paper::MeanSd(m.at("mean_speed_mps"), 2), paper::MeanSd(percent, 2));
    }
    md += "\n";
    std::vector<Axis> axes = {{"--share", s.shares, ""}};
    axes.insert(axes.end(), s.axes.begin(), s.axes.end());
    for (std::size_t a = 0; a < axes.size(); ++a) {
      if (axes[a].values.size() < 2) continue;
      for (const std::string metric : {"contacts", "throughput_veh_per_h"}) {
        figures.push_back(ParameterFigure(figures_dir, fmt::format("sumo_{}_{}", axes[a].option.substr(2), metric),
                                          fmt::format("SUMO {} against {}", metric, axes[a].option), axes[a].option, axes[a].values, metric,
                                          by_axis[a][metric]));
      }
    }
  }
  if (!figures.empty()) {
    paper::RenderFigures(figures, figures_dir, parallel);
    md += "## Figures\n\n";
    for (const paper::Figure& f : figures) md += fmt::format("### {}\n\n![{}](figures/{})\n\n{}\n\n", f.title, f.title, f.file, f.caption);
  }
  const std::string jobs = fmt::format("{} jobs ({} reused), {:.1f} min wall, {:.1f} min compute", e.reused + e.run, e.reused, wall_s / 60,
                                       e.compute_s / 60);
  md += jobs + ". Machine-readable: results.csv (one row per run, group and metric).\n";
  WriteFileAtomically(out / "results.csv", [&](std::ostream& os) { os << csv; });
  WriteFileAtomically(out / "results.md", [&](std::ostream& os) { os << md; });
  fmt::print("{}", md.substr(0, md.find("## Figures")));
  fmt::print("  {}\n  -> {}/results.md (+ results.csv, figures/)\n", jobs, out.string());
  return kExitOk;
}

std::vector<std::string> LocalArgv(const SweepArgs& a, const std::string& aida, int jobs) {
  return {aida, "sweep", "--spec", fs::absolute(a.spec).string(), "--out", fs::absolute(a.out).string(), "--executor", "local", "--jobs",
          std::to_string(jobs), "-q"};
}

int RunSweep(const SweepArgs& a) {
  RequireWritableDirectory(a.out, "--out");
  CheckExecutor(a.run);
  RefuseWhileSubmissionActive("aida-sweep", a.out);
  const auto start = std::chrono::steady_clock::now();
  const std::string aida = fs::read_symlink("/proc/self/exe").string();
  const Spec spec = ReadSpec(a.spec, aida);
  const fs::path out = fs::absolute(a.out);
  const Grid g = PlanGrid(spec, out, aida);
  const int parallel = a.jobs > 0 ? a.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  fmt::print("aida sweep: {} job(s): {} discretisation(s), {} training run(s), {} SUMO run(s); executor {}\n", g.fits.size() + g.jobs.size(),
             g.fits.size(), g.train.size(), g.sumo.size(), a.run.executor);
  const std::vector<fs::path> stale = RemoveStaleTemporaryFiles(out);
  if (!stale.empty()) fmt::print("  removed {} temporary file(s) of an interrupted run, e.g. {}\n", stale.size(), stale.front().string());
  std::fflush(stdout);
  if (a.run.executor == "slurm" &&
      RunStagesOnSlurm("aida-sweep", out, aida, {{"discretisation", &g.fits}, {"runs", &g.jobs}}, LocalArgv(a, aida, a.run.slurm.cpus), a.run.slurm, a.run.no_wait,
                       !a.quiet)) {
    return kExitOk;
  }
  Execution e;
  ExecuteLocally(g.fits, parallel, "sweep: discretisation", !a.quiet, e);
  ExecuteLocally(g.jobs, parallel, "sweep: runs", !a.quiet, e);
  return WriteResults(spec, g, out, parallel, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), e);
}

}  // namespace

CommandRunner RegisterSweep(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand("sweep", "a grid of training and SUMO runs from a spec, locally or on Slurm; one results table and figures");
  cmd->add_option("--spec", a->spec, "sweep spec (JSON; see the README's 'On a cluster')")->required();
  cmd->add_option("--out,-o", a->out, "results directory (reruns resume in it)")->required();
  AddExecutorOptions(*cmd, a->run);
  cmd->add_option("--jobs,-j", a->jobs, "parallel jobs of the local executor (default: the number of cores)")->check(aida::cli_checks::IntegerIn(1, 256));
  cmd->add_flag("--quiet,-q", a->quiet, "no progress output");
  return [a] { return RunSweep(*a); };
}

}  // namespace aida::cli
