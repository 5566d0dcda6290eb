// `aida-monitor plot`: one vehicle's recorded stream as the paper's heat maps (Figs. 8, 9): observations
// over time, pi(a|b_t) with actions sorted by their mean, and b_t(s). Writes the data and gnuplot script
// beside the PNG (<out>.dat / <out>.gp) and renders it with gnuplot.
#include <fmt/core.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "common/belief_heat_maps.h"
#include "core/atomic_file.h"
#include "core/csv_table.h"
#include "core/error.h"
#include "core/json_file.h"

namespace aida::monitor {
namespace fs = std::filesystem;

namespace {

// The space-separated probabilities of one recorded field; a token that is not a finite number in [0, 1]
// (nan, inf, garbage) is an InputError naming the file, line and field. Empty is allowed: models without a
// belief (BC) or an action distribution (IDM) record none.
std::vector<double> Probabilities(const std::string& joined, const fs::path& file, std::size_t row, const char* field) {
  std::vector<double> v;
  std::istringstream in(joined);
  for (std::string token; in >> token;) {
    char* end = nullptr;
    const double x = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || !(x >= 0 && x <= 1 + 1e-9)) {
      throw InputError({file.string(), static_cast<long>(row) + 2, field}, "'" + token + "' is not a probability");
    }
    v.push_back(x);
  }
  return v;
}

}  // namespace

int RunPlot(const std::string& record, const std::string& vehicle, const std::string& out) {
  const fs::path steps_path = fs::path(record) / "steps.csv";
  const CsvTable steps = CsvTable::Read(steps_path);
  const nlohmann::json models = ReadJsonFile(fs::path(record) / "models.json");
  const std::size_t cv = steps.Column("vehicle"), ct = steps.Column("sim_time_ms"), cm = steps.Column("model_id"), cb = steps.Column("belief"),
                    cp = steps.Column("action_probabilities"), cg = steps.Column("gap_m"), cd = steps.Column("rel_speed_mps"),
                    ci = steps.Column("tau_inv_per_s"), ca = steps.Column("commanded_accel_mps2");
  tools::BeliefSeries series;
  tools::HeatMapStyle style;
  for (std::size_t i = 0; i < steps.num_rows(); ++i) {
    if (steps.Text(i, cv) != vehicle) continue;
    if (series.t_s.empty()) {
      for (const auto& m : models) {
        if (m.at("model_id").get<double>() == steps.Number(i, cm)) style.action_means_mps2 = m.at("action_means_mps2").get<std::vector<double>>();
      }
    }
    series.t_s.push_back(steps.Number(i, ct) / 1000.0);
    series.gap_m.push_back(steps.Number(i, cg));
    series.rel_speed_mps.push_back(steps.Number(i, cd));
    series.tau_inv_per_s.push_back(steps.Number(i, ci));
    series.accel_mps2.push_back(steps.Number(i, ca));
    series.belief.push_back(Probabilities(steps.Text(i, cb), steps_path, i, "belief"));
    series.policy.push_back(Probabilities(steps.Text(i, cp), steps_path, i, "action_probabilities"));
  }
  if (series.t_s.empty()) throw InputError({steps_path.string(), 0, "vehicle"}, "no samples of vehicle '" + vehicle + "'");
  style.title = fmt::format("vehicle {} ({} steps)", vehicle, series.t_s.size());
  const std::string base = fs::path(out).replace_extension("").string();
  const std::string plot = tools::WriteBeliefHeatMaps(series, style, base);
  WriteFileAtomically(base + ".gp", [&](std::ostream& os) {
    os << "set terminal pngcairo size 1300,900 font 'DejaVu Sans,10'\n" << fmt::format("set output '{}.tmp'\n", out) << plot << "unset output\n";
  });
  const std::string command = "gnuplot '" + base + ".gp' > '" + base + ".gnuplot.log' 2>&1";
  if (std::system(command.c_str()) != 0) throw InputError({base + ".gp", 0, ""}, "gnuplot failed, see " + base + ".gnuplot.log");
  fs::rename(out + ".tmp", out);
  fmt::print("aida-monitor plot: {} steps of {} -> {}\n", series.t_s.size(), vehicle, out);
  return kExitOk;
}

}  // namespace aida::monitor
