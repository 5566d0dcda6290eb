#include "paper_report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/atomic_file.h"

namespace aida::cli::paper {
namespace fs = std::filesystem;

std::string MeanSd(const std::vector<double>& all_values, int decimals) {
  std::vector<double> values;
  for (double v : all_values) {
    if (!std::isnan(v)) values.push_back(v);
  }
  if (values.empty()) return "–";
  const double sd = evaluation::StandardDeviation(values);
  if (std::isnan(sd)) return fmt::format("{:.{}f}", evaluation::Mean(values), decimals);
  return fmt::format("{:.{}f} ± {:.{}f}", evaluation::Mean(values), decimals, sd, decimals);
}

namespace {

// The paper's Welch's t-tests (Tables V and VI; t = baseline minus AIDA), by metric, group and baseline.
struct PaperWelch {
  double t;
  const char* p;
};
const std::map<std::string, PaperWelch> kPaperWelch = {
    {"mae_iqm_mps2/dense/idm", {16.38, "<0.001"}},   {"mae_iqm_mps2/dense/bc-mlp", {29.74, "<0.001"}},
    {"mae_iqm_mps2/dense/bc-rnn", {16.03, "<0.001"}}, {"mae_iqm_mps2/sparse/idm", {29.11, "<0.001"}},
    {"mae_iqm_mps2/sparse/bc-mlp", {0.44, "0.66"}},   {"mae_iqm_mps2/sparse/bc-rnn", {-0.04, "0.97"}},
    {"ade_iqm_m/dense/idm", {3.05, "<0.01"}},         {"ade_iqm_m/dense/bc-mlp", {-5.46, "<0.001"}},
    {"ade_iqm_m/dense/bc-rnn", {8.73, "<0.001"}},     {"ade_iqm_m/sparse/idm", {58.18, "<0.001"}},
    {"ade_iqm_m/sparse/bc-mlp", {-3.77, "<0.001"}},   {"ade_iqm_m/sparse/bc-rnn", {6.87, "<0.001"}}};

// The paper's fitted IDM parameters (Table IV), mean +- sd over 15 seeds, in kIdmParameterNames order.
const std::vector<std::string> kPaperIdm = {"12.2 ± 0.2", "0.83 ± 0.03", "1.07 ± 0.07", "0.21 ± 0.006", "2.68 ± 0.19", "0.46 ± 0.004"};
const std::vector<std::string> kIdmSymbols = {"v0 (m/s)", "τ (s)", "d0 (m)", "a_max (m/s²)", "b (m/s²)", "σ (m/s²)"};

std::string FormatP(double p) { return p < 0.001 ? "<0.001" : fmt::format("{:.3f}", p); }

// Rows: `models` (default: all of r) x groups, with the number of seeds.
void MetricTable(std::ostream& md, const PaperResults& r, const std::vector<std::pair<Metric, int>>& columns,
                 std::vector<std::string> models = {}) {
  if (models.empty()) models = r.models();
  md << "| model | group | seeds |";
  for (const auto& [m, decimals] : columns) md << ' ' << MetricLabel(m) << " |";
  md << "\n|---|---|---:|";
  for (std::size_t i = 0; i < columns.size(); ++i) md << "---:|";
  md << '\n';
  for (const std::string& model : models) {
    for (const std::string& group : r.groups()) {
      md << "| " << DisplayName(model) << " | " << group << " | " << r.SeedsOf(model).size() << " |";
      for (const auto& [m, decimals] : columns) md << ' ' << MeanSd(r.PerSeed(model, group, m), decimals) << " |";
      md << '\n';
    }
  }
  md << '\n';
}

void EmbedFigure(std::ostream& md, const std::vector<Figure>& figures, const std::string& file) {
  for (const Figure& f : figures) {
    if (f.file == file) md << "![" << f.title << "](figures/" << f.file << ")\n\n*" << f.title << ".* " << f.caption << "\n\n";
  }
}

// Welch's t of each of `models` against AIDA on the offline and online IQMs, from `all`.
void VariantWelch(std::ostream& md, const PaperResults& all, const std::vector<std::string>& models) {
  const std::vector<Comparison> comparisons = all.Comparisons();
  md << "| metric | group | variant | t (variant − AIDA) | df | p |\n|---|---|---|---:|---:|---:|\n";
  for (const Comparison& cmp : comparisons) {
    if (cmp.metric == Metric::kCollisionRate || std::find(models.begin(), models.end(), cmp.baseline) == models.end()) continue;
    md << fmt::format("| {} | {} | {} | {:.2f} | {:.1f} | {}{} |\n", MetricLabel(cmp.metric), cmp.group, DisplayName(cmp.baseline), cmp.welch.t,
                      cmp.welch.degrees_of_freedom, FormatP(cmp.welch.p_two_sided), cmp.welch.p_two_sided < 0.05 ? "*" : "");
  }
  md << '\n';
}

void ProtocolTable(std::ostream& md, const std::vector<ProtocolRow>& rows) {
  md << "## Protocol vs the paper\n\nGenerated from this run's configuration and model files. A row with a reason is a place where "
        "we differ from the paper (or where the paper is silent and we chose).\n\n"
        "| item | this run | paper | why it differs |\n|---|---|---|---|\n";
  for (const ProtocolRow& p : rows) md << fmt::format("| {} | {} | {} | {} |\n", p.item, p.ours, p.paper, p.why.empty() ? "same" : p.why);
  md << '\n';
}

}  // namespace

void WriteReport(const fs::path& path, const PaperResults& r, const PaperResults& all, const std::vector<Figure>& figures,
                 const ReportContext& c) {
  std::ostringstream md;
  md << "# AIDA-SUMO: the paper's evaluation protocol\n\n";
  md << fmt::format("Generated {} by `{}`.\n\n", c.generated_utc, c.command_line);
  md << "| | |\n|---|---|\n";
  md << fmt::format("| data | `{}` (content hash `{}`) |\n", c.data_path, c.data_hash);
  std::string train, test;
  for (const auto& [g, n] : c.train_episodes_by_group) train += fmt::format("{}{} {}", train.empty() ? "" : ", ", n, g);
  for (const auto& [g, n] : c.test_episodes_by_group) test += fmt::format("{}{} {}", test.empty() ? "" : ", ", n, g);
  md << fmt::format("| episodes | train: {}; test: {} |\n", train, test);
  std::string models;
  for (const std::string& m : r.models()) models += (models.empty() ? "" : ", ") + DisplayName(m);
  md << fmt::format("| models | {} (K = {} discrete actions) |\n", models, c.num_actions);
  md << fmt::format("| seeds | {} ({} to {}) |\n", r.seeds().size(), r.seeds().front(), r.seeds().back());
  md << fmt::format("| protocol | {}: {} training epochs (BC, AIDA), {} sampled actions per step offline, up to {} online episodes per group and seed |\n",
                    c.quick ? "**quick** (CI-sized; these numbers are not the paper's protocol)" : "full (paper Sec. V-C)", c.epochs,
                    c.samples_per_step, c.online_episodes);
  md << fmt::format("| code version | `{}` |\n", c.code_version);
  md << fmt::format("| run time | {:.1f} min wall for this invocation; {:.1f} min of compute over all {} jobs ({} reused from an earlier run) |\n\n",
                    c.wall_s / 60, c.compute_s / 60, c.total_jobs, c.reused_jobs);
  md << "Per-seed values: `seeds.csv`; summaries and tests: `summary.json`, `welch.csv`, `idm_parameters.csv`; every run's "
        "model file, evaluation JSON/CSV and log under `runs/<model>/seed<k>/`.\n\n";

  ProtocolTable(md, c.protocol);

  md << "## Offline evaluation: action prediction\n\n"
     << fmt::format("MAE between the recorded acceleration and {} sampled actions per step (IDM: its rule), per test episode; IQM "
                    "over episodes per seed; mean ± sd over seeds.\n\n", c.samples_per_step);
  MetricTable(md, r, {{Metric::kMaeIqm, 3}, {Metric::kMaeMean, 3}});
  EmbedFigure(md, figures, "mae_iqm_per_seed.png");
  EmbedFigure(md, figures, "offline_predictions.png");

  md << "## Online evaluation: the Frenet closed loop\n\n"
        "Each model drives the ego behind the recorded lead; ADE against the recorded ego over every step of the episode "
        "(a collision does not end it: the simulator runs through the overlap, as the paper's does), IQM per seed; "
        "collision rate = share of episodes with any bounding-box overlap; contacts per hour = overlap onsets per hour "
        "driven (the per-episode rate grows with episode length); severity = median closing speed at first contact.\n\n";
  MetricTable(md, r, {{Metric::kAdeIqm, 2}, {Metric::kAdeMean, 2}, {Metric::kCollisionRate, 1}, {Metric::kContactsPerHour, 1},
                      {Metric::kContactSeverity, 2}});
  EmbedFigure(md, figures, "ade_iqm_per_seed.png");
  EmbedFigure(md, figures, "ade_over_time.png");
  EmbedFigure(md, figures, "collision_rate_per_seed.png");

  const std::vector<Comparison> comparisons = r.Comparisons();
  md << "## Welch's t-tests of each baseline against AIDA\n\n";
  if (comparisons.empty()) {
    md << "Not computed: they need AIDA and at least two seeds.\n\n";
  } else {
    md << "Two-sided, unequal variances, Welch-Satterthwaite degrees of freedom, p from the Student t distribution "
          "(Boost.Math); t = (baseline − AIDA) / se, so t > 0 means AIDA's value is lower (better). * marks p < 0.05. "
          "The paper's values (Tables V and VI, 15 seeds) are beside ours.\n\n";
    md << "| metric | group | baseline | t | df | p | paper t | paper p |\n|---|---|---|---:|---:|---:|---:|---:|\n";
    for (const Comparison& cmp : comparisons) {
      const auto paper = kPaperWelch.find(MetricKey(cmp.metric) + "/" + cmp.group + "/" + cmp.baseline);
      md << fmt::format("| {} | {} | {} | {:.2f} | {:.1f} | {}{} | {} | {} |\n", MetricLabel(cmp.metric), cmp.group, DisplayName(cmp.baseline),
                        cmp.welch.t, cmp.welch.degrees_of_freedom, FormatP(cmp.welch.p_two_sided), cmp.welch.p_two_sided < 0.05 ? "*" : "",
                        paper == kPaperWelch.end() ? "–" : fmt::format("{:.2f}", paper->second.t),
                        paper == kPaperWelch.end() ? "–" : paper->second.p);
    }
    md << '\n';
  }

  std::vector<std::string> idm_models;
  for (const std::string& m : r.models()) {
    if (!r.Run(m, r.SeedsOf(m).front()).idm_parameters.empty()) idm_models.push_back(m);
  }
  if (!idm_models.empty()) {
    md << "## Fitted IDM parameters\n\nMean ± sd over seeds (paper Table IV beside; σ is the Gaussian action noise). IDM is the paper's "
          "one-step maximum likelihood; IDM traj., when run, the closed-loop calibration (`aida train --fit trajectory`). A parameter "
          "ending on its bound (v0 60 m/s, τ 0.05 s, d0 0.01 m, ...) is the fit failing, not a finding.\n\n| parameter |";
    for (const std::string& m : idm_models) md << ' ' << paper::DisplayName(m) << " |";
    md << " paper |\n|---|";
    for (std::size_t i = 0; i < idm_models.size(); ++i) md << "---:|";
    md << "---:|\n";
    for (std::size_t k = 0; k < kIdmParameterNames.size(); ++k) {
      md << "| " << kIdmSymbols[k] << " |";
      for (const std::string& m : idm_models) {
        std::vector<double> v;
        for (int seed : r.SeedsOf(m)) v.push_back(r.Run(m, seed).idm_parameters.at(k));
        md << ' ' << MeanSd(v, 3) << " |";
      }
      md << ' ' << kPaperIdm[k] << " |\n";
    }
    md << '\n';
  }

  const std::vector<std::pair<Metric, int>> variant_columns = {{Metric::kMaeIqm, 3}, {Metric::kAdeIqm, 2}, {Metric::kCollisionRate, 1},
                                                               {Metric::kContactsPerHour, 1}};
  if (!c.lambda_models.empty()) {
    md << "## The observation weight λ\n\nAIDA's objective is Σ log π(a|b) + λ Σ log σ(o'|b, a); the paper leaves λ open. Our default "
          "comes from the rule in the protocol table, never from these test-set numbers, which are evidence of the trade-off only.\n\n";
    MetricTable(md, all, variant_columns, c.lambda_models);
    EmbedFigure(md, figures, "lambda_trade_off.png");
  }
  if (!c.ablation_models.empty()) {
    md << "## Ablations of the paper's fixed choices\n\nOne factor at a time from the protocol's AIDA (first row).\n\n";
    std::vector<std::string> rows = {kAida};
    rows.insert(rows.end(), c.ablation_models.begin(), c.ablation_models.end());
    MetricTable(md, all, variant_columns, rows);
    md << "Welch's t-tests of each variant against the protocol's AIDA (t < 0: the variant's value is lower).\n\n";
    VariantWelch(md, all, c.ablation_models);
  }

  bool interpretability = false;
  for (const Figure& f : figures) interpretability |= f.file.rfind("aida_", 0) == 0;
  if (interpretability) {
    md << "## AIDA: what the model perceives, prefers and believes\n\n";
    for (const char* file : {"aida_observations_by_action.png", "aida_observations_by_state.png", "aida_observations_by_preference.png",
                             "dataset_observations_by_acceleration.png", "aida_beliefs_worst_offline.png", "aida_beliefs_online.png"}) {
      EmbedFigure(md, figures, file);
    }
  }
  if (!c.sumo_study_markdown.empty()) {
    md << "## Learned drivers in SUMO traffic\n\nFrom `" << c.sumo_study_path << "` (`aida-sumo study`), shown as written there.\n\n"
       << c.sumo_study_markdown << "\n";
  }
  md << "Each figure's gnuplot script and data are in `figures/src/`; rerun `gnuplot figures/src/<name>.gp` to restyle it.\n";
  WriteFileAtomically(path, [&](std::ostream& os) { os << md.str(); });
}

}  // namespace aida::cli::paper
