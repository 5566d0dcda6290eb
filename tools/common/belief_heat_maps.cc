#include "common/belief_heat_maps.h"

#include <fmt/core.h>

#include <algorithm>
#include <numeric>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace aida::tools {
namespace {

// Image data "t row value" with a blank line between time steps, rows in `order`.
std::string HeatMapData(const std::vector<double>& t_s, const std::vector<std::vector<double>>& values, const std::vector<int>& order) {
  std::ostringstream data;
  for (std::size_t k = 0; k < t_s.size(); ++k) {
    for (std::size_t i = 0; i < order.size(); ++i) data << fmt::format("{:.2f} {} {:.5g}\n", t_s[k], i, values[k][order[i]]);
    data << "\n";
  }
  return data.str();
}

std::vector<int> Identity(std::size_t n) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  return order;
}

}  // namespace

std::string WriteBeliefHeatMaps(const BeliefSeries& e, const HeatMapStyle& style, const std::string& base) {
  if (e.t_s.empty()) throw InputError({base, 0, ""}, "no steps to draw");
  const std::size_t num_actions = e.policy.empty() ? 0 : e.policy.front().size(), num_states = e.belief.empty() ? 0 : e.belief.front().size();
  std::vector<int> action_order = Identity(num_actions);
  const bool labelled = style.action_means_mps2.size() == num_actions;
  if (labelled) {
    std::sort(action_order.begin(), action_order.end(),
              [&](int a, int b) { return style.action_means_mps2[a] < style.action_means_mps2[b]; });
  }
  const std::vector<int> state_order = style.state_order.size() == num_states ? style.state_order : Identity(num_states);
  // Every step must have a full, finite distribution (a recording's row may be empty, nan or inf).
  const auto check = [&](const std::vector<std::vector<double>>& rows, std::size_t n, const char* what) {
    if (!rows.empty() && rows.size() != e.t_s.size()) throw InputError({base, 0, what}, "not one distribution per step");
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto bad = std::find_if(rows[k].begin(), rows[k].end(), [](double p) { return !(p >= -1e-9 && p <= 1 + 1e-9); });
      if (rows[k].size() != n || bad != rows[k].end()) {
        throw InputError({base, 0, what}, fmt::format("step at t = {:.2f} s: {} values, {} expected, each a probability in [0, 1]{}", e.t_s[k],
                                                      rows[k].size(), n, bad != rows[k].end() ? fmt::format(" (found {})", *bad) : ""));
      }
    }
  };
  check(e.policy, num_actions, "policy");
  check(e.belief, num_states, "belief");
  std::ostringstream obs;
  obs << "# t_s gap_m rel_speed_mps tau_inv_per_s accel_mps2\n";
  for (std::size_t k = 0; k < e.t_s.size(); ++k) {
    obs << fmt::format("{:.2f} {:.6g} {:.6g} {:.6g} {:.6g}\n", e.t_s[k], e.gap_m[k], e.rel_speed_mps[k], e.tau_inv_per_s[k], e.accel_mps2[k]);
  }
  const std::string obs_file = base + "_observations.dat", pi_file = base + "_policy.dat", b_file = base + "_belief.dat";
  WriteFileAtomically(obs_file, [&](std::ostream& os) { os << obs.str(); });
  WriteFileAtomically(pi_file, [&](std::ostream& os) { os << HeatMapData(e.t_s, e.policy, action_order); });
  WriteFileAtomically(b_file, [&](std::ostream& os) { os << HeatMapData(e.t_s, e.belief, state_order); });
  std::ostringstream s;
  // noenhanced: vehicle ids such as wb_main.0 are not markup.
  s << fmt::format("set multiplot layout 3,2 columnsfirst title '{}' noenhanced\nset grid\nset xlabel 't (s)'\n", style.title);
  s << fmt::format("set ylabel 'd (m)'\nplot '{}' using 1:2 with lines lw 2 lc rgb '#1f77b4' notitle\n", obs_file);
  s << fmt::format("set ylabel 'dv (m/s)'\nplot '{}' using 1:3 with lines lw 2 lc rgb '#1f77b4' notitle\n", obs_file);
  s << fmt::format("set ylabel 'tau^{{-1}} (1/s)'\nplot '{}' using 1:4 with lines lw 2 lc rgb '#1f77b4' notitle\n", obs_file);
  s << fmt::format("set ylabel '{} acceleration (m/s^2)'\nplot '{}' using 1:5 with lines lw 2 lc rgb 'black' notitle\n", style.accel_kind, obs_file);
  s << fmt::format("unset grid\nset palette defined (0 'white', 1 '#08306b')\nset cbrange [0:1]\nset xrange [{:.2f}:{:.2f}]\n",
                   e.t_s.front() - 0.05, e.t_s.back() + 0.05);
  if (num_actions > 0) {
    std::string tics;
    if (labelled) {
      tics = "set ytics (";
      for (std::size_t i = 0; i < action_order.size(); ++i) {
        tics += fmt::format("{}'{:.2f}' {}", i ? ", " : "", style.action_means_mps2[action_order[i]], i);
      }
      tics += ") font ',8'\n";
    }
    s << fmt::format("set yrange [-0.5:{}]\nset ylabel '{}'\n{}set cblabel 'pi(a|b_t)'\nplot '{}' using 1:2:3 with image notitle\n",
                     num_actions - 0.5, labelled ? "action (mean, m/s^2)" : "action", tics, pi_file);
  } else {
    s << "set ylabel 'no action distribution (IDM)'\nplot 0 notitle\n";
  }
  if (num_states > 0) {
    s << fmt::format("set yrange [-0.5:{}]\nset ytics autofreq\nset ylabel '{}'\nset cblabel 'b_t(s)'\nplot '{}' using 1:2:3 with image notitle\n",
                     num_states - 0.5, style.state_axis, b_file);
  } else {
    s << "set ytics autofreq\nset ylabel 'no belief (not AIDA)'\nplot 0 notitle\n";
  }
  s << "unset multiplot\n";
  return s.str();
}

}  // namespace aida::tools
