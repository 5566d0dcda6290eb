// `aida-monitor plot`: one vehicle's recorded stream as the paper's heat maps (Figs. 8, 9): observations
// over time, pi(a|b_t) with actions sorted by their mean, and b_t(s). Writes the data and gnuplot script
// beside the PNG (<out>.dat / <out>.gp) and renders it with gnuplot.
#include <fmt/core.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <sstream>

#include "core/atomic_file.h"
#include "core/csv_table.h"
#include "core/error.h"
#include "core/json_file.h"

namespace aida::monitor {
namespace fs = std::filesystem;

namespace {

std::vector<double> Numbers(const std::string& joined) {
  std::vector<double> v;
  std::istringstream in(joined);
  for (double x; in >> x;) v.push_back(x);
  return v;
}

}  // namespace

int RunPlot(const std::string& record, const std::string& vehicle, const std::string& out) {
  const CsvTable steps = CsvTable::Read(fs::path(record) / "steps.csv");
  const nlohmann::json models = ReadJsonFile(fs::path(record) / "models.json");
  const std::size_t cv = steps.Column("vehicle"), ct = steps.Column("sim_time_ms"), cm = steps.Column("model_id"), cb = steps.Column("belief"),
                    cp = steps.Column("action_probabilities"), cg = steps.Column("gap_m"), cd = steps.Column("rel_speed_mps"),
                    ci = steps.Column("tau_inv_per_s"), ca = steps.Column("commanded_accel_mps2");
  std::ostringstream obs, pi, belief;
  std::vector<double> means;
  int rows = 0;
  std::size_t num_states = 0, num_actions = 0;
  for (std::size_t i = 0; i < steps.num_rows(); ++i) {
    if (steps.Text(i, cv) != vehicle) continue;
    if (means.empty()) {
      for (const auto& m : models) {
        if (m.at("model_id").get<double>() == steps.Number(i, cm)) means = m.at("action_means_mps2").get<std::vector<double>>();
      }
    }
    const double t_s = steps.Number(i, ct) / 1000.0;
    obs << fmt::format("{:.2f} {} {} {} {}\n", t_s, steps.Text(i, cg), steps.Text(i, cd), steps.Text(i, ci), steps.Text(i, ca));
    const std::vector<double> b = Numbers(steps.Text(i, cb)), p = Numbers(steps.Text(i, cp));
    num_states = b.size();
    num_actions = p.size();
    std::vector<int> order(p.size());
    std::iota(order.begin(), order.end(), 0);
    if (means.size() == p.size()) std::sort(order.begin(), order.end(), [&](int x, int y) { return means[x] < means[y]; });
    for (std::size_t k = 0; k < order.size(); ++k) pi << fmt::format("{:.2f} {} {:.5g}\n", t_s, k, p[order[k]]);
    for (std::size_t k = 0; k < b.size(); ++k) belief << fmt::format("{:.2f} {} {:.5g}\n", t_s, k, b[k]);
    pi << '\n';
    belief << '\n';
    ++rows;
  }
  if (rows == 0) throw InputError({(fs::path(record) / "steps.csv").string(), 0, "vehicle"}, "no samples of vehicle '" + vehicle + "'");
  const std::string base = fs::path(out).replace_extension("").string();
  WriteFileAtomically(base + "_observations.dat", [&](std::ostream& os) { os << obs.str(); });
  WriteFileAtomically(base + "_policy.dat", [&](std::ostream& os) { os << pi.str(); });
  WriteFileAtomically(base + "_belief.dat", [&](std::ostream& os) { os << belief.str(); });
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1300,900 font 'DejaVu Sans,10'\n" << fmt::format("set output '{}.tmp'\n", out);
  gp << fmt::format("set multiplot layout 3,2 columnsfirst title 'vehicle {} ({} steps)'\nset xlabel 't (s)'\nset grid\n", vehicle, rows);
  gp << fmt::format("set ylabel 'd (m)'\nplot '{}_observations.dat' using 1:2 with lines lw 2 notitle\n", base);
  gp << fmt::format("set ylabel 'dv (m/s)'\nplot '{}_observations.dat' using 1:3 with lines lw 2 notitle\n", base);
  gp << fmt::format("set ylabel 'tau^{{-1}} (1/s)'\nplot '{}_observations.dat' using 1:4 with lines lw 2 notitle\n", base);
  gp << fmt::format("set ylabel 'commanded acceleration (m/s^2)'\nplot '{}_observations.dat' using 1:5 with lines lw 2 lc rgb 'black' notitle\n", base);
  gp << "unset grid\nset palette defined (0 'white', 1 '#08306b')\nset cbrange [0:1]\n";
  if (num_actions > 0) {
    gp << fmt::format("set yrange [-0.5:{}]\nset ylabel 'action (sorted by mean)'\nplot '{}_policy.dat' using 1:2:3 with image notitle\n",
                      num_actions - 0.5, base);
  } else {
    gp << "set ylabel 'no action distribution (IDM)'\nplot 0 notitle\n";
  }
  if (num_states > 0) {
    gp << fmt::format("set yrange [-0.5:{}]\nset ylabel 'state'\nplot '{}_belief.dat' using 1:2:3 with image notitle\n", num_states - 0.5, base);
  } else {
    gp << "set ylabel 'no belief (not AIDA)'\nplot 0 notitle\n";
  }
  gp << "unset multiplot\nunset output\n";
  WriteFileAtomically(base + ".gp", [&](std::ostream& os) { os << gp.str(); });
  const std::string command = "gnuplot '" + base + ".gp' > '" + base + ".gnuplot.log' 2>&1";
  if (std::system(command.c_str()) != 0) throw InputError({base + ".gp", 0, ""}, "gnuplot failed, see " + base + ".gnuplot.log");
  fs::rename(out + ".tmp", out);
  fmt::print("aida-monitor plot: {} steps of {} -> {}\n", rows, vehicle, out);
  return kExitOk;
}

}  // namespace aida::monitor
