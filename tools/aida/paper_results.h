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
#include "paper_variants.h"

namespace aida::cli::paper {

// Online metrics beyond the paper's: contact onsets per hour driven (the per-episode rate grows with episode
// length) and severity, the median closing speed at first contact (NaN for a seed without contacts).
enum class Metric { kMaeIqm, kMaeMean, kAdeIqm, kAdeMean, kCollisionRate, kContactsPerHour, kContactSeverity };
inline const std::vector<Metric> kAllMetrics = {Metric::kMaeIqm,        Metric::kMaeMean,         Metric::kAdeIqm,
                                                Metric::kAdeMean,       Metric::kCollisionRate,   Metric::kContactsPerHour,
                                                Metric::kContactSeverity};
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
  std::vector<double> idm_parameters;          // IDM-type models only
  long num_parameters = 0;                     // of the model file
  nlohmann::json hyperparameters, training;    // the model file's records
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
  // `runs` holds every (model, seed) run; `model_order` lists their models in report order. Models may have
  // different seeds (the ablations run fewer).
  PaperResults(std::vector<SeedRun> runs, const std::vector<std::string>& model_order);

  const std::vector<std::string>& models() const { return models_; }
  const std::vector<std::string>& groups() const { return groups_; }
  const std::vector<int>& seeds() const { return seeds_; }  // union over models
  std::vector<int> SeedsOf(const std::string& model) const;
  const std::vector<SeedRun>& runs() const { return runs_; }
  const SeedRun& Run(const std::string& model, int seed) const;
  // The metric of every seed of `model` in `group`, in the order of SeedsOf(model).
  std::vector<double> PerSeed(const std::string& model, const std::string& group, Metric metric) const;
  // Seed with the lowest metric (the paper's "best performing seed").
  int BestSeed(const std::string& model, const std::string& group, Metric metric) const;
  // AIDA against every other model for MAE IQM, ADE IQM and collision rate; empty without AIDA or with one
  // seed; a model with one seed is skipped.
  std::vector<Comparison> Comparisons() const;

  // seeds.csv (one row per model, seed and group), welch.csv, idm_parameters.csv and summary.json in `dir`.
  void WriteFiles(const std::filesystem::path& dir, const nlohmann::json& run_info) const;

 private:
  std::vector<SeedRun> runs_;
  std::vector<std::string> models_, groups_;
  std::vector<int> seeds_;
};

}  // namespace aida::cli::paper
