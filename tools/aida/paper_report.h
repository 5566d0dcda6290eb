// The Markdown report of `aida paper`: what was run (data, seeds, models, code version, run time), the
// tables beside the paper's (offline MAE, online ADE and collision rates as mean +- sd over seeds, Welch's
// t-tests, fitted IDM parameters) and the figures.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "paper_figures.h"
#include "paper_results.h"

namespace aida::cli::paper {

// One row of the report's "Protocol vs the paper" table, generated from the run's actual configuration.
struct ProtocolRow {
  std::string item, ours, paper, why;  // why: empty when ours is the paper's
};

struct ReportContext {
  std::string command_line, code_version, generated_utc;
  std::string data_path, data_hash;
  std::vector<std::pair<std::string, int>> test_episodes_by_group, train_episodes_by_group;
  int num_actions = 0;
  bool quick = false;
  int samples_per_step = 30, online_episodes = 100, epochs = 500;
  double wall_s = 0, compute_s = 0;  // this invocation; sum over all jobs (including resumed ones)
  int reused_jobs = 0, total_jobs = 0;
  std::vector<ProtocolRow> protocol;
  std::vector<std::string> ablation_models, lambda_models;  // run names in `all` (report sections when non-empty)
  std::string sumo_study_markdown, sumo_study_path;  // `aida-sumo study`'s study.md (a section when non-empty)
};

// "0.123 +- 0.004" over the finite values; the sd is omitted for one value, "–" for none.
std::string MeanSd(const std::vector<double>& values, int decimals);

// `results` holds the protocol's models (the main tables and figures); `all` also the ablation and sweep
// variants, reported in their own sections beside the protocol's AIDA.
void WriteReport(const std::filesystem::path& path, const PaperResults& results, const PaperResults& all,
                 const std::vector<Figure>& figures, const ReportContext& context);

}  // namespace aida::cli::paper
