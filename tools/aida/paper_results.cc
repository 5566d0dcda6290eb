#include "paper_results.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_file.h"
#include "model_io/model_file.h"

namespace aida::cli::paper {
namespace fs = std::filesystem;

std::string MetricKey(Metric m) {
  switch (m) {
    case Metric::kMaeIqm: return "mae_iqm_mps2";
    case Metric::kMaeMean: return "mae_mean_mps2";
    case Metric::kAdeIqm: return "ade_iqm_m";
    case Metric::kAdeMean: return "ade_mean_m";
    case Metric::kCollisionRate: return "collision_rate_percent";
    case Metric::kContactsPerHour: return "contacts_per_hour";
    case Metric::kContactSeverity: return "median_contact_closing_speed_mps";
  }
  return "";
}

std::string MetricLabel(Metric m) {
  switch (m) {
    case Metric::kMaeIqm: return "offline MAE IQM (m/s^2)";
    case Metric::kMaeMean: return "offline MAE mean (m/s^2)";
    case Metric::kAdeIqm: return "online ADE IQM (m)";
    case Metric::kAdeMean: return "online ADE mean (m)";
    case Metric::kCollisionRate: return "lead-vehicle collision rate (%)";
    case Metric::kContactsPerHour: return "contacts per hour driven";
    case Metric::kContactSeverity: return "closing speed at contact (m/s)";
  }
  return "";
}

namespace {

// results[<model file stem>][group][key] of an evaluation JSON.
const nlohmann::json& ResultsOf(const nlohmann::json& evaluation, const fs::path& file, const std::string& name) {
  if (!evaluation.contains("results") || !evaluation["results"].contains(name)) {
    throw InputError({file.string(), 0, "results." + name}, "no results for model '" + name + "'");
  }
  return evaluation["results"][name];
}

double NumberAt(const nlohmann::json& j, const std::string& key, const fs::path& file) {
  if (!j.contains(key) || !j[key].is_number()) throw InputError({file.string(), 0, key}, "missing or not a number");
  return j[key].get<double>();
}

}  // namespace

SeedRun LoadSeedRun(const fs::path& dir, const fs::path& model_file, const std::string& model, int seed, double wall_s) {
  SeedRun run;
  run.model = model;
  run.seed = seed;
  run.dir = dir;
  run.model_file = model_file;
  run.wall_s = wall_s;
  const std::string name = model_file.stem().string();
  const fs::path offline_path = dir / "offline.json", online_path = dir / "online.json";
  const nlohmann::json offline = ReadJsonFile(offline_path), online = ReadJsonFile(online_path);
  for (const auto& [group, r] : ResultsOf(offline, offline_path, name).items()) {
    GroupMetrics& g = run.groups[group];
    g.values[Metric::kMaeIqm] = NumberAt(r, MetricKey(Metric::kMaeIqm), offline_path);
    g.values[Metric::kMaeMean] = NumberAt(r, MetricKey(Metric::kMaeMean), offline_path);
    g.offline_episodes = static_cast<int>(NumberAt(r, "episodes", offline_path));
  }
  for (const auto& [group, r] : ResultsOf(online, online_path, name).items()) {
    GroupMetrics& g = run.groups[group];
    for (Metric m : {Metric::kAdeIqm, Metric::kAdeMean, Metric::kCollisionRate, Metric::kContactsPerHour}) {
      g.values[m] = NumberAt(r, MetricKey(m), online_path);
    }
    const std::string severity = MetricKey(Metric::kContactSeverity);
    g.values[Metric::kContactSeverity] = r.contains(severity) && r[severity].is_number() ? r[severity].get<double>()
                                                                                          : std::numeric_limits<double>::quiet_NaN();
    g.online_episodes = static_cast<int>(NumberAt(r, "episodes", online_path));
  }
  for (const auto& [group, g] : run.groups) {
    if (g.values.size() != kAllMetrics.size()) {
      throw InputError({dir.string(), 0, group}, "lane group evaluated only offline or only online");
    }
  }
  const model_io::ModelFile file = model_io::ReadModelFile(model_file);
  run.num_parameters = static_cast<long>(file.parameters.size());
  run.hyperparameters = file.hyperparameters;
  run.training = file.training;
  if (file.model_type == "idm") run.idm_parameters.assign(file.parameters.data(), file.parameters.data() + file.parameters.size());
  return run;
}

PaperResults::PaperResults(std::vector<SeedRun> runs, const std::vector<std::string>& model_order) : runs_(std::move(runs)) {
  std::sort(runs_.begin(), runs_.end(), [](const SeedRun& a, const SeedRun& b) { return std::tie(a.model, a.seed) < std::tie(b.model, b.seed); });
  std::set<int> seeds;
  std::set<std::string> groups;
  for (const std::string& m : model_order) {
    if (std::any_of(runs_.begin(), runs_.end(), [&](const SeedRun& r) { return r.model == m; })) models_.push_back(m);
  }
  for (const SeedRun& r : runs_) {
    seeds.insert(r.seed);
    for (const auto& [g, metrics] : r.groups) groups.insert(g);
  }
  seeds_.assign(seeds.begin(), seeds.end());
  groups_.assign(groups.begin(), groups.end());
  for (const SeedRun& r : runs_) {
    for (const std::string& g : groups_) {
      if (!r.groups.count(g)) throw InputError({r.dir.string(), 0, g}, "lane group missing from this run's evaluation");
    }
  }
}

const SeedRun& PaperResults::Run(const std::string& model, int seed) const {
  for (const SeedRun& r : runs_) {
    if (r.model == model && r.seed == seed) return r;
  }
  AIDA_ASSERT(false, "no such run");
  return runs_.front();
}

std::vector<int> PaperResults::SeedsOf(const std::string& model) const {
  std::vector<int> seeds;
  for (const SeedRun& r : runs_) {
    if (r.model == model) seeds.push_back(r.seed);
  }
  return seeds;
}

std::vector<double> PaperResults::PerSeed(const std::string& model, const std::string& group, Metric metric) const {
  std::vector<double> values;
  for (const SeedRun& r : runs_) {
    if (r.model == model) values.push_back(r.groups.at(group).values.at(metric));
  }
  return values;
}

int PaperResults::BestSeed(const std::string& model, const std::string& group, Metric metric) const {
  const std::vector<double> v = PerSeed(model, group, metric);
  return SeedsOf(model)[static_cast<std::size_t>(std::min_element(v.begin(), v.end()) - v.begin())];
}

std::vector<Comparison> PaperResults::Comparisons() const {
  std::vector<Comparison> out;
  if (std::find(models_.begin(), models_.end(), kAida) == models_.end() || SeedsOf(kAida).size() < 2) return out;
  for (Metric metric : {Metric::kMaeIqm, Metric::kAdeIqm, Metric::kCollisionRate}) {
    for (const std::string& group : groups_) {
      for (const std::string& baseline : models_) {
        if (baseline == kAida || SeedsOf(baseline).size() < 2) continue;
        out.push_back({baseline, group, metric,
                       evaluation::WelchTTest(PerSeed(baseline, group, metric), PerSeed(kAida, group, metric))});
      }
    }
  }
  return out;
}

void PaperResults::WriteFiles(const fs::path& dir, const nlohmann::json& run_info) const {
  std::ostringstream seeds_csv, welch_csv, idm_csv;
  seeds_csv << "model,seed,group";
  for (Metric m : kAllMetrics) seeds_csv << ',' << MetricKey(m);
  seeds_csv << ",offline_episodes,online_episodes,wall_s\n";
  for (const SeedRun& r : runs_) {
    for (const auto& [group, g] : r.groups) {
      seeds_csv << fmt::format("{},{},{}", r.model, r.seed, group);
      for (Metric m : kAllMetrics) seeds_csv << (std::isnan(g.values.at(m)) ? std::string(",") : fmt::format(",{:.6g}", g.values.at(m)));
      seeds_csv << fmt::format(",{},{},{:.1f}\n", g.offline_episodes, g.online_episodes, r.wall_s);
    }
  }
  nlohmann::json summary = nlohmann::json::object();
  for (const std::string& model : models_) {
    for (const std::string& group : groups_) {
      for (Metric m : kAllMetrics) {
        std::vector<double> v = PerSeed(model, group, m);
        nlohmann::json per_seed = nlohmann::json::array();
        for (double x : v) per_seed.push_back(std::isnan(x) ? nlohmann::json() : nlohmann::json(x));
        v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
        const double mean = evaluation::Mean(v), sd = evaluation::StandardDeviation(v);
        summary[model][group][MetricKey(m)] = {{"mean", std::isnan(mean) ? nlohmann::json() : nlohmann::json(mean)},
                                               {"sd", std::isnan(sd) ? nlohmann::json() : nlohmann::json(sd)},
                                               {"per_seed", per_seed}};
      }
    }
  }
  welch_csv << "metric,group,baseline,t,df,p_two_sided\n";
  nlohmann::json welch = nlohmann::json::array();
  for (const Comparison& c : Comparisons()) {
    welch_csv << fmt::format("{},{},{},{:.6g},{:.6g},{:.6g}\n", MetricKey(c.metric), c.group, c.baseline, c.welch.t,
                             c.welch.degrees_of_freedom, c.welch.p_two_sided);
    welch.push_back({{"metric", MetricKey(c.metric)}, {"group", c.group}, {"baseline", c.baseline}, {"sign", "baseline minus aida"}, {"t", c.welch.t},
                     {"df", c.welch.degrees_of_freedom}, {"p_two_sided", c.welch.p_two_sided}});
  }
  nlohmann::json idm = nlohmann::json::object();
  idm_csv << "model,seed";
  for (const std::string& n : kIdmParameterNames) idm_csv << ',' << n;
  idm_csv << '\n';
  // Every IDM-type model (the paper's one-step fit, and e.g. the closed-loop calibration idm-trajectory).
  for (const std::string& model : models_) {
    if (Run(model, SeedsOf(model).front()).idm_parameters.empty()) continue;
    for (int seed : SeedsOf(model)) {
      idm_csv << model << ',' << seed;
      for (double p : Run(model, seed).idm_parameters) idm_csv << fmt::format(",{:.6g}", p);
      idm_csv << '\n';
    }
    nlohmann::json& parameters = idm[model];
    for (std::size_t k = 0; k < kIdmParameterNames.size(); ++k) {
      std::vector<double> v;
      for (int seed : SeedsOf(model)) v.push_back(Run(model, seed).idm_parameters.at(k));
      const double sd = evaluation::StandardDeviation(v);
      parameters[kIdmParameterNames[k]] = {{"mean", evaluation::Mean(v)}, {"sd", std::isnan(sd) ? nlohmann::json() : nlohmann::json(sd)}};
    }
  }
  WriteFileAtomically(dir / "seeds.csv", [&](std::ostream& os) { os << seeds_csv.str(); });
  WriteFileAtomically(dir / "welch.csv", [&](std::ostream& os) { os << welch_csv.str(); });
  WriteFileAtomically(dir / "idm_parameters.csv", [&](std::ostream& os) { os << idm_csv.str(); });
  WriteJsonFile(dir / "summary.json",
                {{"run", run_info}, {"models", models_}, {"groups", groups_}, {"seeds", seeds_}, {"metrics", summary},
                 {"welch_aida_vs_baseline", welch}, {"idm_parameters", idm}},
                1);
}

}  // namespace aida::cli::paper
