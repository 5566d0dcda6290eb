// The results of `aida paper`: per model and seed, the offline and online metrics per lane group (read
// from the run's offline.json / online.json) and IDM's fitted parameters; their summary across seeds
// (mean +- sd) and the two-sided Welch's t-tests of each baseline against AIDA (paper Tables V, VI).
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "evaluation/statistics.h"

namespace aida::cli::paper {

// Model types in the paper's order; AIDA is compared against the others.
inline const std::vector<std::string> kAllModels = {"idm", "bc-mlp", "bc-rnn", "aida"};
inline const std::string kAida = "aida";
std::string DisplayName(const std::string& model);  // "IDM", "BC-MLP", "BC-RNN", "AIDA"

enum class Metric { kMaeIqm, kMaeMean, kAdeIqm, kAdeMean, kCollisionRate };
inline const std::vector<Metric> kAllMetrics = {Metric::kMaeIqm, Metric::kMaeMean, Metric::kAdeIqm, Metric::kAdeMean,
                                                Metric::kCollisionRate};
std::string MetricKey(Metric m);    // e.g. "mae_iqm_mps2"
std::string MetricLabel(Metric m);  // e.g. "offline MAE IQM (m/s^2)"

struct GroupMetrics {
  std::map<Metric, double> values;
  int offline_episodes = 0, online_episodes = 0;
};

// IDM parameters in model-file order with the paper's names.
inline const std::vector<std::string> kIdmParameterNames = {"v0_mps", "tau_s", "d0_m", "a_max_mps2", "b_mps2", "sigma_mps2"};

struct SeedRun {
  std::string model;
  int seed = 0;
  std::filesystem::path dir, model_file;
  std::map<std::string, GroupMetrics> groups;  // by lane group
  std::vector<double> idm_parameters;          // IDM only
  double wall_s = 0;                           // training + evaluation time of the job
};

// Reads the run in `dir` (offline.json, online.json, the model file); InputErrors name the file.
SeedRun LoadSeedRun(const std::filesystem::path& dir, const std::filesystem::path& model_file, const std::string& model,
                    int seed, double wall_s);

struct Comparison {
  std::string baseline, group;
  Metric metric;
  evaluation::WelchResult welch;  // baseline minus AIDA (the paper's sign: t > 0 when AIDA's value is lower)
};

class PaperResults {
 public:
  // `runs` holds every (model, seed) of the protocol.
  explicit PaperResults(std::vector<SeedRun> runs);

  const std::vector<std::string>& models() const { return models_; }
  const std::vector<std::string>& groups() const { return groups_; }
  const std::vector<int>& seeds() const { return seeds_; }
  const std::vector<SeedRun>& runs() const { return runs_; }
  const SeedRun& Run(const std::string& model, int seed) const;
  // The metric of every seed of `model` in `group`, in seed order.
  std::vector<double> PerSeed(const std::string& model, const std::string& group, Metric metric) const;
  // Seed with the lowest metric (the paper's "best performing seed").
  int BestSeed(const std::string& model, const std::string& group, Metric metric) const;
  // AIDA against each baseline for MAE IQM, ADE IQM and collision rate; empty without AIDA or with one seed.
  std::vector<Comparison> Comparisons() const;

  // seeds.csv (one row per model, seed and group), welch.csv, idm_parameters.csv and summary.json in `dir`.
  void WriteFiles(const std::filesystem::path& dir, const nlohmann::json& run_info) const;

 private:
  std::vector<SeedRun> runs_;
  std::vector<std::string> models_, groups_;
  std::vector<int> seeds_;
};

}  // namespace aida::cli::paper
