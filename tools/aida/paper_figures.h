// The figures of `aida paper` (paper Figs. 3-9), drawn with gnuplot from the per-seed result files. Each
// figure leaves its gnuplot script and data beside it (figures/src/), so a user can restyle it and rerun
// `gnuplot figures/src/<name>.gp`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "paper_results.h"

namespace aida::cli::paper {

struct Figure {
  std::string file;     // PNG name inside the figures directory
  std::string title;    // for the report
  std::string caption;  // what it shows and which seed / episode
};

// An AIDA closed-loop episode with belief traces (evaluate online's online_beliefs_<model>.csv).
struct TracedEpisode {
  std::filesystem::path csv;
  int seed = -1, episode = -1;
  std::string group, selection;  // selection: "collision" or "worst_ade"
};

// The first collision of AIDA's online traces, `preferred_seed` first, then the other seeds; without any
// collision, the worst-ADE episode of `preferred_seed` in the first group.
TracedEpisode FindCollisionTrace(const PaperResults& results, int preferred_seed);

struct FigureInputs {
  std::filesystem::path aida_inspect_dir;  // `aida inspect` of AIDA's best seed; empty without AIDA
  int aida_seed = -1;                      // that seed
  TracedEpisode online_episode;            // for the closed-loop belief heat maps
  std::filesystem::path online_inspect_dir;  // `aida inspect` of online_episode.seed (state ordering)
  // The observation-weight sweep (aida paper --lambda-sweep): lambda and its run name in `all`, ascending.
  const PaperResults* all = nullptr;
  std::vector<std::pair<double, std::string>> lambda_models;
};

// Writes every figure's data and script to `figures_dir`/src, renders the PNGs (gnuplot, in parallel) and
// returns them in report order. Throws InputError naming the script and its log when gnuplot fails.
std::vector<Figure> MakeFigures(const PaperResults& results, const FigureInputs& inputs, const std::filesystem::path& figures_dir,
                                int parallel);

// One line of a line chart: its legend entry and its (x, y) points in x order.
struct Series {
  std::string title;
  std::vector<std::pair<double, double>> points;
};

// A line chart with points (figures/src/<name>.gp and its data), rendered by RenderFigures. `x_tics`
// (optional) labels x positions, for parameters whose values are not numbers.
Figure LineChart(const std::filesystem::path& figures_dir, const std::string& name, const std::string& title, const std::string& x_label,
                 const std::string& y_label, const std::vector<Series>& series, const std::vector<std::pair<double, std::string>>& x_tics,
                 std::string caption);

// Renders the figures' scripts with gnuplot, `parallel` at a time; each PNG replaces an earlier one only
// once gnuplot succeeded. InputError when gnuplot is missing or fails.
void RenderFigures(const std::vector<Figure>& figures, const std::filesystem::path& figures_dir, int parallel);

}  // namespace aida::cli::paper
