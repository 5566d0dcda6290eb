#include "paper_figures.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "common/belief_heat_maps.h"
#include "core/atomic_file.h"
#include "core/csv_table.h"
#include "core/error.h"
#include "core/json_file.h"
#include "common/job_pool.h"

namespace aida::cli::paper {
namespace {

namespace fs = std::filesystem;

// Colours per model (paper order) and per lane group.
const std::vector<std::string> kModelColours = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"};
const std::vector<std::string> kGroupColours = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd"};
constexpr const char* kTerminal = "set terminal pngcairo enhanced size {},{} font 'DejaVu Sans,10'\n";

std::string ModelColour(const std::string& model) {
  const auto it = std::find(kProtocolModels.begin(), kProtocolModels.end(), model);
  return kModelColours[static_cast<std::size_t>(it - kProtocolModels.begin()) % kModelColours.size()];
}

std::string RunName(const std::string& model, int seed) { return fmt::format("{}-seed{}", model, seed); }

// A figure being written: its data files and script under src/, rendered later.
class FigureWriter {
 public:
  FigureWriter(const fs::path& figures_dir, std::string name, int width_px, int height_px)
      : dir_(figures_dir), name_(std::move(name)) {
    script_ << fmt::format(kTerminal, width_px, height_px);
    // Rendered to a temporary name; MakeFigures renames it once gnuplot succeeded.
    script_ << fmt::format("set output '{}'\n", TemporaryPathFor(dir_ / (name_ + ".png")).string());
  }
  // Writes `text` as src/<name>_<suffix>.dat and returns its quoted path for the script.
  std::string Data(const std::string& suffix, const std::string& text) {
    const fs::path p = dir_ / "src" / (name_ + "_" + suffix + ".dat");
    WriteFileAtomically(p, [&](std::ostream& os) { os << text; });
    return "'" + p.string() + "'";
  }
  std::ostringstream& script() { return script_; }
  // Prefix of this figure's data files, src/<name>, for writers that name their own suffixes.
  fs::path DataBase() const { return dir_ / "src" / name_; }
  Figure Finish(std::string title, std::string caption) {
    script_ << "unset output\n";
    WriteFileAtomically(ScriptPath(), [&](std::ostream& os) { os << script_.str(); });
    return {name_ + ".png", std::move(title), std::move(caption)};
  }
  fs::path ScriptPath() const { return dir_ / "src" / (name_ + ".gp"); }

 private:
  fs::path dir_;
  std::string name_;
  std::ostringstream script_;
};

std::string XticsOfModels(const std::vector<std::string>& models) {
  std::string tics = "set xtics (";
  for (std::size_t m = 0; m < models.size(); ++m) tics += fmt::format("{}'{}' {}", m ? ", " : "", DisplayName(models[m]), m);
  return tics + ")\n";
}

// Per-seed strip plot of one metric: a point per seed, models on x (spread within a band), groups by colour.
Figure SeedStrip(const PaperResults& r, Metric metric, const fs::path& dir, const std::string& name) {
  FigureWriter f(dir, name, 720, 480);
  std::ostringstream data;
  const std::size_t n = r.seeds().size(), G = r.groups().size();
  for (std::size_t g = 0; g < G; ++g) {
    data << "# group " << r.groups()[g] << ": x value seed\n";
    for (std::size_t m = 0; m < r.models().size(); ++m) {
      const std::vector<double> v = r.PerSeed(r.models()[m], r.groups()[g], metric);
      for (std::size_t k = 0; k < n; ++k) {
        // Deterministic spread: groups side by side, seeds evenly within each group's band.
        const double band = 0.7 / static_cast<double>(G);
        const double x = static_cast<double>(m) - 0.35 + band * (static_cast<double>(g) + (k + 0.5) / static_cast<double>(n));
        data << fmt::format("{:.4f} {:.6g} {}\n", x, v[k], r.seeds()[k]);
      }
    }
    data << "\n\n";
  }
  const std::string file = f.Data("seeds", data.str());
  auto& s = f.script();
  s << XticsOfModels(r.models()) << fmt::format("set xrange [-0.6:{}]\n", r.models().size() - 0.4);
  s << fmt::format("set ylabel '{}'\nset grid ytics\nset key outside right top\n", MetricLabel(metric));
  if (metric == Metric::kCollisionRate) s << "set yrange [0:*]\n";
  s << "plot ";
  for (std::size_t g = 0; g < G; ++g) {
    s << fmt::format("{}{} index {} using 1:2 with points pt 7 ps 1.1 lc rgb '{}' title '{}'", g ? ", " : "", file, g,
                     kGroupColours[g % kGroupColours.size()], r.groups()[g]);
  }
  s << "\n";
  return f.Finish(MetricLabel(metric) + " per seed",
                  fmt::format("Each point is one seed ({} seeds); colour is the test condition (lane group).", n));
}

// Per-step predicted mean +- 1 sd of each model's best seed against the recorded acceleration, on one test
// episode per group that every model traced (evaluate offline --trace-seed 0).
Figure OfflinePredictions(const PaperResults& r, const fs::path& dir) {
  FigureWriter f(dir, "offline_predictions", 560 * static_cast<int>(r.groups().size()), 440);
  auto& s = f.script();
  s << fmt::format("set multiplot layout 1,{}\n", r.groups().size());
  s << "set xlabel 't (s)'\nset ylabel 'acceleration (m/s^2)'\nset grid\nset key top left font ',8'\n";
  std::string caption = "Predicted acceleration (mean, shaded: +-1 sd of the sampled actions) of each model's best seed "
                        "by MAE IQM against the recorded one:";
  for (const std::string& group : r.groups()) {
    // Traces per model: episode -> rows.
    std::map<std::string, std::map<int, std::vector<std::array<double, 4>>>> traces;
    std::map<std::string, int> best;
    for (const std::string& model : r.models()) {
      best[model] = r.BestSeed(model, group, Metric::kMaeIqm);
      const SeedRun& run = r.Run(model, best[model]);
      const CsvTable t = CsvTable::Read(run.dir / "offline_traces.csv");
      const std::size_t cg = t.Column("group"), ce = t.Column("episode"), ct = t.Column("t"), ca = t.Column("accel_mps2"),
                        cm = t.Column("predicted_mean_mps2"), cs = t.Column("predicted_sd_mps2");
      for (std::size_t i = 0; i < t.num_rows(); ++i) {
        if (t.Text(i, cg) != group) continue;
        traces[model][static_cast<int>(t.Number(i, ce))].push_back({0.1 * t.Number(i, ct), t.Number(i, ca), t.Number(i, cm), t.Number(i, cs)});
      }
    }
    // The smallest episode id traced by every model.
    std::set<int> common;
    for (const auto& [episode, rows] : traces[r.models().front()]) common.insert(episode);
    for (const auto& [model, by_episode] : traces) {
      std::set<int> keep;
      for (int e : common) {
        if (by_episode.count(e)) keep.insert(e);
      }
      common = keep;
    }
    if (common.empty()) throw InputError({dir.string(), 0, group}, "no offline trace episode common to all models");
    const int episode = *common.begin();
    std::ostringstream data;
    for (const std::string& model : r.models()) {
      data << "# " << model << " seed " << best[model] << ": t_s recorded mean sd\n";
      for (const auto& row : traces[model][episode]) data << fmt::format("{:.1f} {:.6g} {:.6g} {:.6g}\n", row[0], row[1], row[2], row[3]);
      data << "\n\n";
    }
    const std::string file = f.Data(group, data.str());
    s << fmt::format("set title '{} test episode {}'\nplot ", group, episode);
    for (std::size_t m = 0; m < r.models().size(); ++m) {
      const std::string colour = ModelColour(r.models()[m]);
      s << fmt::format("{} index {} using 1:($3-$4):($3+$4) with filledcurves fs transparent solid 0.18 noborder lc rgb '{}' notitle, ",
                       file, m, colour);
      s << fmt::format("{} index {} using 1:3 with lines lw 2 lc rgb '{}' title '{} (seed {})', ", file, m, colour,
                       DisplayName(r.models()[m]), best[r.models()[m]]);
    }
    s << fmt::format("{} index 0 using 1:2 with lines lw 2.5 lc rgb 'black' title 'recorded'\n", file);
    caption += fmt::format(" {} episode {};", group, episode);
  }
  s << "unset multiplot\n";
  caption.back() = '.';
  return f.Finish("Example offline predictions", caption);
}

// Mean deviation from the recorded ego over time of each model's best seed by ADE IQM.
Figure AdeOverTime(const PaperResults& r, const fs::path& dir) {
  constexpr int kMinEpisodes = 10;  // the curve ends where fewer episodes are still running (paper truncates too)
  FigureWriter f(dir, "ade_over_time", 560 * static_cast<int>(r.groups().size()), 440);
  auto& s = f.script();
  s << fmt::format("set multiplot layout 1,{}\n", r.groups().size());
  s << "set xlabel 't (s)'\nset ylabel 'mean deviation from the recorded ego (m)'\nset grid\nset key top left\n";
  for (const std::string& group : r.groups()) {
    std::ostringstream data;
    std::vector<int> best;
    for (const std::string& model : r.models()) {
      best.push_back(r.BestSeed(model, group, Metric::kAdeIqm));
      const CsvTable t = CsvTable::Read(r.Run(model, best.back()).dir / "online_ade_over_time.csv");
      const std::size_t cg = t.Column("group"), ct = t.Column("t_s"), cd = t.Column("mean_deviation_m"), cn = t.Column("episodes");
      data << "# " << model << ": t_s mean_deviation_m episodes\n";
      double min_episodes = -1;  // kMinEpisodes, or all episodes when fewer were simulated
      for (std::size_t i = 0; i < t.num_rows(); ++i) {
        if (t.Text(i, cg) != group) continue;
        if (min_episodes < 0) min_episodes = std::min<double>(kMinEpisodes, t.Number(i, cn));
        if (t.Number(i, cn) < min_episodes) continue;
        data << fmt::format("{} {} {}\n", t.Text(i, ct), t.Text(i, cd), t.Text(i, cn));
      }
      data << "\n\n";
    }
    const std::string file = f.Data(group, data.str());
    s << fmt::format("set title '{}'\nplot ", group);
    for (std::size_t m = 0; m < r.models().size(); ++m) {
      s << fmt::format("{}{} index {} using 1:2 with lines lw 2 lc rgb '{}' title '{} (seed {})'", m ? ", " : "", file, m,
                       ModelColour(r.models()[m]), DisplayName(r.models()[m]), best[m]);
    }
    s << "\n";
  }
  s << "unset multiplot\n";
  return f.Finish("Online deviation over time",
                  fmt::format("Mean Euclidean (s, d) deviation from the recorded ego per time step over the closed-loop test "
                              "episodes, best seed of each model by ADE IQM; curves end where fewer than {} episodes (or fewer than all, "
                              "when fewer were run) remain.",
                              kMinEpisodes));
}

// Observation samples of O(o|s) on the three feature pairs, coloured by `column` of the samples file.
Figure ObservationScatter(const fs::path& samples_csv, const fs::path& dir, const std::string& name, const std::string& colour_column,
                          const std::string& palette, const std::string& colour_label, const std::string& title, const std::string& caption) {
  const CsvTable t = CsvTable::Read(samples_csv);
  const std::size_t cd = t.Column("gap_m"), cv = t.Column("rel_speed_mps"), ci = t.Column("tau_inv_per_s"), cc = t.Column(colour_column);
  std::ostringstream data;
  data << "# gap_m rel_speed_mps tau_inv_per_s " << colour_column << "\n";
  double max_abs = 0;
  for (std::size_t i = 0; i < t.num_rows(); ++i) {
    const double c = t.Number(i, cc);
    max_abs = std::max(max_abs, std::abs(c));
    data << fmt::format("{} {} {} {:.6g}\n", t.Text(i, cd), t.Text(i, cv), t.Text(i, ci), c);
  }
  FigureWriter f(dir, name, 1500, 460);
  const std::string file = f.Data("samples", data.str());
  auto& s = f.script();
  s << palette << "\n";
  if (colour_column == "action_accel_mps2" || colour_column == "accel_mps2") s << fmt::format("set cbrange [{}:{}]\n", -max_abs, max_abs);
  s << fmt::format("set cblabel '{}'\nset multiplot layout 1,3 title '{}'\nset grid\n", colour_label, title);
  const std::array<std::array<const char*, 4>, 3> panels = {{{"1", "2", "d (m)", "dv (m/s)"},
                                                              {"1", "3", "d (m)", "tau^{-1} (1/s)"},
                                                              {"2", "3", "dv (m/s)", "tau^{-1} (1/s)"}}};
  for (const auto& p : panels) {
    s << fmt::format("set xlabel '{}'\nset ylabel '{}'\nplot {} using {}:{}:4 with points pt 7 ps 0.35 lc palette notitle\n", p[2], p[3],
                     file, p[0], p[1]);
  }
  s << "unset multiplot\n";
  return f.Finish(title, caption);
}

// Belief and action heat maps of one AIDA episode (paper Figs. 8, 9; common/belief_heat_maps.h), states
// sorted by their mean tau^-1.
tools::BeliefSeries ReadBeliefEpisode(const fs::path& csv, const std::string& key_column, const std::string& key, int episode) {
  const CsvTable t = CsvTable::Read(csv);
  const std::size_t ce = t.Column("episode"), ct = t.Column("t"), cd = t.Column("gap_m"), cv = t.Column("rel_speed_mps"),
                    ci = t.Column("tau_inv_per_s"), ca = t.Column("accel_mps2"), ck = t.Column(key_column);
  std::vector<std::size_t> cb, cp;
  for (std::size_t c = 0; c < t.header().size(); ++c) {
    const std::string& h = t.header()[c];
    if (h.size() > 1 && h[0] == 'b' && std::isdigit(static_cast<unsigned char>(h[1]))) cb.push_back(c);
    if (h.size() > 2 && h.compare(0, 2, "pi") == 0 && std::isdigit(static_cast<unsigned char>(h[2]))) cp.push_back(c);
  }
  tools::BeliefSeries e;
  for (std::size_t i = 0; i < t.num_rows(); ++i) {
    if (static_cast<int>(t.Number(i, ce)) != episode || t.Text(i, ck) != key) continue;
    e.t_s.push_back(0.1 * t.Number(i, ct));
    e.gap_m.push_back(t.Number(i, cd));
    e.rel_speed_mps.push_back(t.Number(i, cv));
    e.tau_inv_per_s.push_back(t.Number(i, ci));
    e.accel_mps2.push_back(t.Number(i, ca));
    e.belief.emplace_back();
    e.policy.emplace_back();
    for (std::size_t c : cb) e.belief.back().push_back(t.Number(i, c));
    for (std::size_t c : cp) e.policy.back().push_back(t.Number(i, c));
  }
  if (e.t_s.empty()) throw InputError({csv.string(), 0, "episode"}, fmt::format("no rows of episode {} ({})", episode, key));
  return e;
}

Figure BeliefHeatMaps(const tools::BeliefSeries& e, const nlohmann::json& summary, const fs::path& dir, const std::string& name,
                      bool recorded_actions, const std::string& title, const std::string& caption) {
  tools::HeatMapStyle style;
  style.title = title;
  style.accel_kind = recorded_actions ? "recorded" : "commanded";
  style.action_means_mps2 = summary.at("action_means_mps2").get<std::vector<double>>();
  std::vector<double> state_tau_inv;
  for (const auto& st : summary.at("states")) state_tau_inv.push_back(st.at("mean_observation").at(2).get<double>());
  style.state_order.resize(state_tau_inv.size());
  std::iota(style.state_order.begin(), style.state_order.end(), 0);
  std::sort(style.state_order.begin(), style.state_order.end(), [&](int a, int b) { return state_tau_inv[a] < state_tau_inv[b]; });
  style.state_axis = "state (sorted by mean tau^{-1})";
  FigureWriter f(dir, name, 1300, 900);
  f.script() << tools::WriteBeliefHeatMaps(e, style, f.DataBase().string());
  return f.Finish(title, caption);
}

// The lambda sweep: offline MAE IQM, online ADE IQM and collision rate against lambda (log scale), mean +- sd
// over seeds, one line per lane group.
Figure LambdaTradeOff(const PaperResults& r, const std::vector<std::pair<double, std::string>>& lambdas, const fs::path& dir) {
  FigureWriter f(dir, "lambda_trade_off", 1500, 440);
  auto& s = f.script();
  s << "set multiplot layout 1,3\nset logscale x\nset xlabel 'observation weight λ'\nset grid\nset key top left font ',8'\n";
  for (Metric metric : {Metric::kMaeIqm, Metric::kAdeIqm, Metric::kCollisionRate}) {
    std::ostringstream data;
    for (const std::string& group : r.groups()) {
      data << "# group " << group << ": lambda mean sd seeds\n";
      for (const auto& [lambda, model] : lambdas) {
        const std::vector<double> v = r.PerSeed(model, group, metric);
        const double sd = evaluation::StandardDeviation(v);
        data << fmt::format("{:.6g} {:.6g} {:.6g} {}\n", lambda, evaluation::Mean(v), std::isnan(sd) ? 0.0 : sd, v.size());
      }
      data << "\n\n";
    }
    const std::string file = f.Data(MetricKey(metric), data.str());
    s << fmt::format("set ylabel '{}'\n", MetricLabel(metric)) << (metric == Metric::kCollisionRate ? "set yrange [0:*]\n" : "set autoscale y\n");
    s << "plot ";
    for (std::size_t g = 0; g < r.groups().size(); ++g) {
      s << fmt::format("{}{} index {} using 1:2:3 with yerrorlines pt 7 lc rgb '{}' title '{}'", g ? ", " : "", file, g,
                       kGroupColours[g % kGroupColours.size()], r.groups()[g]);
    }
    s << "\n";
  }
  s << "unset multiplot\n";
  return f.Finish("The observation weight λ: offline against online",
                  "AIDA trained with each λ (mean ± sd over its seeds): what λ gives the policy term (offline MAE) it takes from the "
                  "observation model that the closed loop (ADE, collisions) relies on.");
}

}  // namespace

TracedEpisode FindCollisionTrace(const PaperResults& r, int preferred_seed) {
  std::vector<int> seeds = {preferred_seed};
  for (int s : r.seeds()) {
    if (s != preferred_seed) seeds.push_back(s);
  }
  TracedEpisode fallback;
  for (int seed : seeds) {
    const fs::path csv = r.Run(kAida, seed).dir / ("online_beliefs_" + RunName(kAida, seed) + ".csv");
    const CsvTable t = CsvTable::Read(csv);
    const std::size_t cg = t.Column("group"), ce = t.Column("episode"), cs = t.Column("selection");
    for (std::size_t i = 0; i < t.num_rows(); ++i) {
      const TracedEpisode e{csv, seed, static_cast<int>(t.Number(i, ce)), t.Text(i, cg), t.Text(i, cs)};
      if (e.selection == "collision") return e;
      if (seed == preferred_seed && fallback.seed < 0 && e.group == r.groups().front()) fallback = e;
    }
  }
  return fallback;
}

std::vector<Figure> MakeFigures(const PaperResults& r, const FigureInputs& in, const fs::path& dir, int parallel) {
  fs::create_directories(dir / "src");
  std::vector<Figure> figures = {SeedStrip(r, Metric::kMaeIqm, dir, "mae_iqm_per_seed"), OfflinePredictions(r, dir),
                                 SeedStrip(r, Metric::kAdeIqm, dir, "ade_iqm_per_seed"), AdeOverTime(r, dir),
                                 SeedStrip(r, Metric::kCollisionRate, dir, "collision_rate_per_seed")};
  if (!in.aida_inspect_dir.empty()) {
    const fs::path samples = in.aida_inspect_dir / "observation_samples.csv";
    const std::string seed_note = fmt::format("AIDA seed {} (best dense MAE IQM), ", in.aida_seed);
    figures.push_back(ObservationScatter(samples, dir, "aida_observations_by_action", "action_accel_mps2",
                                         "set palette defined (0 '#d7191c', 0.5 '#ffffbf', 1 '#1a9641')", "policy action (m/s^2)",
                                         "AIDA observation samples coloured by the chosen action",
                                         seed_note + "200 samples of O(o|s) per state; colour is the mean acceleration of the policy's most likely action."));
    figures.push_back(ObservationScatter(samples, dir, "aida_observations_by_state", "state", "set palette rgb 33,13,10",
                                         "state", "AIDA observation samples coloured by state",
                                         seed_note + "the same samples coloured by the hidden state that generated them."));
    figures.push_back(ObservationScatter(samples, dir, "aida_observations_by_preference", "log_preference",
                                         "set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21918c', 0.75 '#5ec962', 1 '#fde725')",
                                         "log preference density", "AIDA observation samples coloured by preference",
                                         seed_note + "colour is log P~(o) = log sum_s P~(s) O(o|s); bright is preferred."));
    figures.push_back(ObservationScatter(in.aida_inspect_dir / "beliefs.csv", dir, "dataset_observations_by_acceleration", "accel_mps2",
                                         "set palette defined (0 '#d7191c', 0.5 '#ffffbf', 1 '#1a9641')", "recorded acceleration (m/s^2)",
                                         "Test-set observations coloured by the recorded acceleration",
                                         "Every step of the test episodes, for comparison with the model's samples."));
    const nlohmann::json summary = ReadJsonFile(in.aida_inspect_dir / "model_summary.json");
    // Worst offline episode of this seed in the first (training) group.
    const SeedRun& run = r.Run(kAida, in.aida_seed);
    const CsvTable episodes = CsvTable::Read(run.dir / "offline_episodes.csv");
    const std::size_t cg = episodes.Column("group"), ce = episodes.Column("episode"), cm = episodes.Column("mae_mps2");
    int worst = -1;
    double worst_mae = -1;
    for (std::size_t i = 0; i < episodes.num_rows(); ++i) {
      if (episodes.Text(i, cg) == r.groups().front() && episodes.Number(i, cm) > worst_mae) {
        worst_mae = episodes.Number(i, cm);
        worst = static_cast<int>(episodes.Number(i, ce));
      }
    }
    if (worst >= 0) {
      figures.push_back(BeliefHeatMaps(ReadBeliefEpisode(in.aida_inspect_dir / "beliefs.csv", "group", r.groups().front(), worst), summary,
                                       dir, "aida_beliefs_worst_offline", true,
                                       fmt::format("AIDA worst offline episode ({} episode {}, MAE {:.3f} m/s^2)", r.groups().front(), worst, worst_mae),
                                       seed_note + "beliefs conditioned on the recorded actions; actions sorted by mean, states by mean tau^-1."));
    }
    const TracedEpisode& c = in.online_episode;
    if (c.seed >= 0) {
      const bool collided = c.selection == "collision";
      figures.push_back(BeliefHeatMaps(
          ReadBeliefEpisode(c.csv, "selection", c.selection, c.episode), ReadJsonFile(in.online_inspect_dir / "model_summary.json"), dir,
          "aida_beliefs_online", false,
          fmt::format("AIDA closed loop, {} ({} episode {}, seed {})", collided ? "a lead-vehicle collision" : "worst ADE (no collision in any seed)",
                      c.group, c.episode, c.seed),
          collided ? "Frenet simulator; the episode runs on through the overlap of the bounding boxes, as in the paper."
                   : "No AIDA seed collided; the episode with the largest ADE of the chosen seed is shown."));
    }
  }
  if (in.all != nullptr && in.lambda_models.size() >= 2) figures.push_back(LambdaTradeOff(*in.all, in.lambda_models, dir));
  RenderFigures(figures, dir, parallel);
  return figures;
}

Figure LineChart(const fs::path& dir, const std::string& name, const std::string& title, const std::string& x_label, const std::string& y_label,
                 const std::vector<Series>& series, const std::vector<std::pair<double, std::string>>& x_tics, std::string caption) {
  FigureWriter f(dir, name, 720, 480);
  auto& gp = f.script();
  gp << fmt::format("set title '{}' noenhanced\nset xlabel '{}' noenhanced\nset ylabel '{}' noenhanced\nset key outside right noenhanced\nset grid\n",
                    title, x_label, y_label);
  if (!x_tics.empty()) {
    gp << "set xtics (";
    for (std::size_t i = 0; i < x_tics.size(); ++i) gp << fmt::format("{}'{}' {}", i ? ", " : "", x_tics[i].second, x_tics[i].first);
    gp << ")\n";
  }
  gp << "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\nplot ";
  for (std::size_t k = 0; k < series.size(); ++k) {
    std::string data;
    for (const auto& [x, y] : series[k].points) data += fmt::format("{} {}\n", x, y);
    gp << fmt::format("{}{} using 1:2 with linespoints lw 2 pt 7 title '{}'", k ? ", " : "", f.Data(std::to_string(k), data), series[k].title);
  }
  gp << "\n";
  return f.Finish(title, std::move(caption));
}

void RenderFigures(const std::vector<Figure>& figures, const fs::path& dir, int parallel) {
  // In parallel; PNGs replace earlier ones only when gnuplot succeeded.
  std::vector<Job> jobs;
  for (const Figure& fig : figures) {
    const std::string name = fs::path(fig.file).stem().string();
    const fs::path script = dir / "src" / (name + ".gp"), png = dir / fig.file;
    jobs.push_back({name, {{"/usr/bin/gnuplot", script.string()}}, dir / "src" / (name + ".log"),
                    [png](double) { fs::rename(TemporaryPathFor(png), png); }});
  }
  if (!fs::exists("/usr/bin/gnuplot")) {
    throw InputError({"/usr/bin/gnuplot", 0, ""}, "gnuplot is not installed (bash tools/install-deps.sh installs gnuplot-nox)");
  }
  fs::remove(dir / "src" / "render.log");
  const std::vector<JobOutcome> outcomes = RunJobs(jobs, parallel, "figures", false);
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    if (!outcomes[i].ok) {
      throw InputError({jobs[i].commands[0][1], 0, ""}, "gnuplot failed (exit " + std::to_string(outcomes[i].exit_status) + "), see " +
                                                            jobs[i].log.string());
    }
  }
}

}  // namespace aida::cli::paper
