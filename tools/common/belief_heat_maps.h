// The paper's belief and action heat maps (Figs. 8, 9) of one vehicle's steps, shared by `aida paper` and
// `aida-monitor plot`: a 3 x 2 gnuplot multiplot with the observations (d, dv, tau^-1) and the acceleration
// over time on the left, pi(a | b_t) and b_t(s) as images on the right.
#pragma once

#include <string>
#include <vector>

namespace aida::tools {

// One vehicle's (or episode's) steps; belief and policy rows may be empty (no beliefs: BC/IDM; no action
// distribution: IDM).
struct BeliefSeries {
  std::vector<double> t_s, gap_m, rel_speed_mps, tau_inv_per_s, accel_mps2;
  std::vector<std::vector<double>> belief, policy;
};

struct HeatMapStyle {
  std::string title;
  std::string accel_kind = "commanded";  // the acceleration panel's label: recorded or commanded
  std::vector<double> action_means_mps2;  // the action rows are sorted by these (and labelled) when sizes match
  std::vector<int> state_order;           // belief rows in this order; identity when empty
  std::string state_axis = "state";
};

// Writes <base>_observations.dat, <base>_policy.dat and <base>_belief.dat (atomically) and returns the
// gnuplot commands of the multiplot (without terminal and output). InputError when `series` is empty.
std::string WriteBeliefHeatMaps(const BeliefSeries& series, const HeatMapStyle& style, const std::string& base);

}  // namespace aida::tools
