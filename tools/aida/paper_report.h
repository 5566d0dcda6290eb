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

struct ReportContext {
  std::string command_line, code_version, generated_utc;
  std::string data_path, data_hash;
  std::vector<std::pair<std::string, int>> test_episodes_by_group, train_episodes_by_group;
  int num_actions = 0;
  bool quick = false;
  int samples_per_step = 30, online_episodes = 100, epochs = 500;
  double wall_s = 0, compute_s = 0;  // this invocation; sum over all jobs (including resumed ones)
  int reused_jobs = 0, total_jobs = 0;
};

// "0.123 +- 0.004"; the sd is omitted for one seed.
std::string MeanSd(const std::vector<double>& values, int decimals);

void WriteReport(const std::filesystem::path& path, const PaperResults& results, const std::vector<Figure>& figures,
                 const ReportContext& context);

}  // namespace aida::cli::paper
