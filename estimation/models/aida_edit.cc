#include "models/aida_edit.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/core.h>

#include "features/car_following_features.h"
#include "models/aida_inspection.h"
#include "models/efe.h"
#include "models/gaussian_observation.h"

namespace aida::models {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

double NearCrashRegion::BoundaryGap(double closing_mps) const {
  if (trigger == NearCrashTrigger::kTimeToCollision) return max_ttc_s * closing_mps;
  return closing_mps * closing_mps / (2 * min_drac_mps2);
}

bool NearCrashRegion::Contains(double gap_m, double rel_speed_mps) const {
  const double closing = -rel_speed_mps;
  return gap_m >= min_gap_m && gap_m <= max_gap_m && closing >= min_closing_mps && closing <= max_closing_mps &&
         gap_m <= BoundaryGap(closing);
}

std::string NearCrashRegion::Describe() const {
  return trigger == NearCrashTrigger::kTimeToCollision ? fmt::format("TTC <= {:g} s", max_ttc_s)
                                                       : fmt::format("DRAC >= {:.3g} m/s^2", min_drac_mps2);
}

namespace {

// (gap, rel_speed, tau^-1) on an n x n grid of gaps [min_gap, max_gap] and speeds [min_closing, max_closing]
// with rel_speed = sign * speed, keeping only the points inside the region when `inside_only`.
Eigen::Matrix3Xd GapSpeedGrid(const NearCrashRegion& region, int n, double sign, bool inside_only) {
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(n) * n);
  Eigen::Index kept = 0;
  for (int i = 0; i < n; ++i) {
    const double gap = region.min_gap_m + (region.max_gap_m - region.min_gap_m) * i / std::max(1, n - 1);
    for (int j = 0; j < n; ++j) {
      const double speed = region.min_closing_mps + (region.max_closing_mps - region.min_closing_mps) * j / std::max(1, n - 1);
      const double rel_speed = sign * speed;
      if (inside_only && !region.Contains(gap, rel_speed)) continue;
      points.col(kept++) << gap, rel_speed, features::InverseTimeToCollision(gap, rel_speed, region.lead_width_m);
    }
  }
  return points.leftCols(kept);
}

}  // namespace

Eigen::Matrix3Xd NearCrashObservations(const NearCrashRegion& region, int n) { return GapSpeedGrid(region, n, -1, true); }

Eigen::Matrix3Xd OpeningObservations(const NearCrashRegion& region, int n) { return GapSpeedGrid(region, n, +1, false); }

Eigen::Matrix3Xd CloseGapObservations(const NearCrashRegion& region, double close_gap_m, int n) {
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(n) * n);
  Eigen::Index k = 0;
  for (int i = 0; i < n; ++i) {
    const double gap = close_gap_m * i / std::max(1, n - 1);
    for (int j = 0; j < n; ++j) {
      const double closing = region.min_closing_mps * j / std::max(1, n - 1);
      points.col(k++) << gap, -closing, features::InverseTimeToCollision(gap, -closing, region.lead_width_m);
    }
  }
  return points;
}

void NearCrashEditOptions::Validate() const {
  const NearCrashRegion& r = region;
  Require(std::isfinite(r.max_ttc_s) && r.max_ttc_s > 0, "max TTC must be a positive number of seconds");
  Require(std::isfinite(r.min_drac_mps2) && r.min_drac_mps2 >= 0,
          "the required deceleration must be >= 0 m/s^2 (0: the learned strongest brake)");
  Require(std::isfinite(r.min_gap_m) && std::isfinite(r.max_gap_m) && r.min_gap_m >= 0 && r.max_gap_m > r.min_gap_m,
          "the gap range must satisfy 0 <= min_gap < max_gap");
  Require(std::isfinite(r.min_closing_mps) && std::isfinite(r.max_closing_mps) && r.min_closing_mps > 0 &&
              r.max_closing_mps > r.min_closing_mps,
          "the closing-speed range must satisfy 0 < min_closing < max_closing");
  Require(std::isfinite(r.lead_width_m) && r.lead_width_m > 0, "the lead width must be positive");
  Require(entry_probability > 0 && entry_probability < 0.5, "the entry probability must lie in (0, 0.5)");
  Require(std::isfinite(preference_gap_nats) && preference_gap_nats > 0, "the preference gap must be a positive number of nats");
  Require(max_escape > 0 && max_escape < 1, "the escape probability must lie in (0, 1)");
  Require(std::isfinite(variance_floor) && variance_floor > 0, "the variance floor must be positive");
  Require(std::isfinite(emergency_brake_mps2) && emergency_brake_mps2 >= 0, "the emergency brake must be >= 0 m/s^2 (0: none)");
  Require(misuse > 0 && misuse < 1, "the misuse probability must lie in (0, 1)");
  Require(std::isfinite(close_gap_m) && close_gap_m >= 0 && close_gap_m <= r.max_gap_m, "the close gap must lie in [0, max_gap] m (0: none)");
  Require(misuse + entry_probability < 1, "the misuse and entry probabilities must sum to less than 1");
  Require(near_crash_bands >= 1 && near_crash_bands <= 10, "the near-crash bands must number 1 to 10");
  Require((near_crash_bands + 2) * entry_probability < 0.5, "the entry probabilities of the added states must sum to less than 0.5");
}

Eigen::VectorXd Widen(const AidaLayout& layout, const Eigen::VectorXd& theta, const AidaLayout& wider, int action_offset) {
  const int S = layout.num_states, A = layout.num_actions, D = layout.obs_dim;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(wider.num_parameters());
  for (int a = 0; a < A; ++a) {
    for (int to = 0; to < S; ++to) {
      for (int from = 0; from < S; ++from) {
        out[wider.transition_index(a + action_offset, from, to)] = theta[layout.transition_index(a, from, to)];
      }
    }
  }
  out.segment(wider.preference_offset(), S) = theta.segment(layout.preference_offset(), S);
  out.segment(wider.initial_offset(), S) = theta.segment(layout.initial_offset(), S);
  out.segment(wider.mean_offset(), static_cast<Eigen::Index>(S) * D) = theta.segment(layout.mean_offset(), static_cast<Eigen::Index>(S) * D);
  const Eigen::Index cholesky = static_cast<Eigen::Index>(layout.num_cholesky_blocks()) * layout.cholesky_block_size();
  out.segment(wider.cholesky_offset(), cholesky) = theta.segment(layout.cholesky_offset(), cholesky);
  out.segment(wider.flow_offset(), layout.num_flow()) = theta.segment(layout.flow_offset(), layout.num_flow());
  return out;
}

std::vector<int> NearCrashEdit::added_states() const {
  std::vector<int> states;
  for (const AddedState& b : near_crash) states.push_back(b.state);
  if (close_gap.state >= 0) states.push_back(close_gap.state);
  return states;
}

namespace {

// The moments of a region's grid points in the flow's base space (diagonal for a diagonal covariance,
// floored per dimension), and q: the learned states that explain the region, its mean posterior under a
// uniform prior, b(s|o) proportional to O(o|s).
AddedState FitAddedState(int state, const Eigen::Matrix3Xd& physical, const AidaLayout& layout, const AidaPlan& plan,
                         const InputScaling& scaling, double variance_floor) {
  AddedState added;
  added.state = state;
  added.num_region_points = static_cast<int>(physical.cols());
  Eigen::Matrix3Xd x(3, physical.cols());
  Eigen::VectorXd q = Eigen::VectorXd::Zero(layout.num_states);
  for (Eigen::Index k = 0; k < physical.cols(); ++k) {
    const Eigen::VectorXd o = (physical.col(k) - scaling.mean).cwiseQuotient(scaling.sd);
    Eigen::VectorXd xk = o;
    if (layout.has_flow()) FlowForward<double>(layout, plan.masked_flow.data(), o, xk);
    x.col(k) = xk;
    const Eigen::VectorXd l = ObservationLogDensities(layout, plan, o);
    const Eigen::VectorXd posterior = (l.array() - l.maxCoeff()).exp().matrix();
    q += posterior / posterior.sum();
  }
  added.escape_target = q / q.sum();
  added.base_mean = x.rowwise().mean();
  const Eigen::Matrix3Xd centred = x.colwise() - added.base_mean;
  added.base_covariance = centred * centred.transpose() / static_cast<double>(x.cols());
  if (layout.covariance == CovarianceType::kDiagonal) added.base_covariance = Eigen::Matrix3d(added.base_covariance.diagonal().asDiagonal());
  for (int i = 0; i < 3; ++i) added.base_covariance(i, i) = std::max(added.base_covariance(i, i), variance_floor);
  return added;
}

// Writes an added state's Gaussian into theta of `wide` (log-diagonal, then the strict lower triangle).
void WriteGaussian(const AidaLayout& wide, const AddedState& added, Eigen::VectorXd& out) {
  const int D = wide.obs_dim;
  out.segment(wide.mean_offset() + static_cast<Eigen::Index>(added.state) * D, D) = added.base_mean;
  const Eigen::Matrix3d l = added.base_covariance.llt().matrixL();
  double* block = out.data() + wide.cholesky_offset() + static_cast<Eigen::Index>(wide.cholesky_block_of_state(added.state)) * wide.cholesky_block_size();
  for (int i = 0; i < D; ++i) block[i] = std::log(l(i, i));
  if (wide.covariance == CovarianceType::kFull) {
    int m = D;
    for (int i = 1; i < D; ++i) {
      for (int j = 0; j < i; ++j) block[m++] = l(i, j);
    }
  }
}

}  // namespace

NearCrashEdit EditForNearCrash(const AidaLayout& layout, const Eigen::VectorXd& theta, const InputScaling& scaling,
                               const Eigen::VectorXd& action_means_mps2, const NearCrashEditOptions& options) {
  options.Validate();
  Require(layout.obs_dim == 3, "the edit needs the observation (gap, rel_speed, tau_inv)");
  Require(layout.covariance != CovarianceType::kTied, "a tied covariance has no per-state block for the near-crash state");
  Require(theta.size() == layout.num_parameters(), "parameter count does not match the layout");
  Require(action_means_mps2.size() == layout.num_actions, "one mean acceleration per action");
  const double strongest_brake = action_means_mps2.minCoeff();
  Require(strongest_brake < 0, "no action brakes (every action mean is >= 0)");
  const int S = layout.num_states, A = layout.num_actions;
  const bool close_gap = options.close_gap_m > 0;
  const int B = options.near_crash_bands;
  const int added = B + (close_gap ? 1 : 0) + (options.opening ? 1 : 0);

  AidaPlan plan;
  ComputePlan(layout, theta.data(), plan);
  NearCrashEdit edit;
  edit.region = options.region;
  edit.close_gap_m = options.close_gap_m;
  if (edit.region.trigger == NearCrashTrigger::kRequiredDeceleration && edit.region.min_drac_mps2 == 0) {
    edit.region.min_drac_mps2 = -strongest_brake;
  }
  edit.layout = layout;
  edit.layout.num_states = S + added;
  edit.danger_state = S;
  const bool emergency = options.emergency_brake_mps2 > 0;
  Require(!emergency || -options.emergency_brake_mps2 < strongest_brake, "the emergency brake must be stronger than every learned action");
  edit.action_offset = emergency ? 1 : 0;
  edit.layout.num_actions = A + edit.action_offset;
  edit.action_means_mps2.resize(edit.layout.num_actions);
  if (emergency) edit.action_means_mps2[0] = -options.emergency_brake_mps2;
  edit.action_means_mps2.tail(A) = action_means_mps2;
  const double m_min = edit.action_means_mps2.minCoeff(), m_max = edit.action_means_mps2.maxCoeff();
  const bool accelerate = options.opening && options.opening_response == OpeningResponse::kAccelerate;
  Require(!accelerate || m_max > 0, "no action accelerates (every action mean is <= 0), so the opening state cannot be left by accelerating");

  // The added states' Gaussians: the moments of their regions in the flow's base space. Braking out of
  // one lands in q, the learned states nearest to its region: the danger resolved, the agent is back where
  // it was; escaping to the preferred states instead would make a detour through s* attractive (the
  // learned states' policies then choose E to get there).
  const double closing_ratio = edit.region.max_closing_mps / edit.region.min_closing_mps;
  for (int b = 0; b < B; ++b) {
    NearCrashRegion band = edit.region;
    band.min_closing_mps = edit.region.min_closing_mps * std::pow(closing_ratio, static_cast<double>(b) / B);
    band.max_closing_mps = edit.region.min_closing_mps * std::pow(closing_ratio, static_cast<double>(b + 1) / B);
    const Eigen::Matrix3Xd points = NearCrashObservations(band, 60);
    Require(points.cols() >= 10, fmt::format("near-crash band {} ({:.3g}-{:.3g} m/s closing) holds fewer than 10 grid points", b + 1,
                                             band.min_closing_mps, band.max_closing_mps));
    edit.bands.push_back(band);
    edit.near_crash.push_back(FitAddedState(S + b, points, layout, plan, scaling, options.variance_floor));
  }
  if (close_gap) {
    edit.close_gap = FitAddedState(S + B, CloseGapObservations(edit.region, options.close_gap_m, 30), layout, plan, scaling, options.variance_floor);
  }
  if (options.opening) {
    edit.opening = FitAddedState(S + added - 1, OpeningObservations(edit.region, 60), layout, plan, scaling, options.variance_floor);
  }
  const std::vector<int> danger_states = edit.added_states();
  std::vector<const AddedState*> danger_models;  // in the order of `danger_states`
  for (const AddedState& band : edit.near_crash) danger_models.push_back(&band);
  if (close_gap) danger_models.push_back(&edit.close_gap);
  std::vector<int> states = danger_states;  // every added state
  if (options.opening) states.push_back(edit.opening.state);

  const AidaLayout& wide = edit.layout;
  Eigen::VectorXd& out = edit.parameters = Widen(layout, theta, wide, edit.action_offset);
  // A row's learned logits plus, per added state d, logit(s, d) = logsumexp_s' logit(s, s') + log(p_d / (1 - sum p))
  // give T(s, d) = p_d exactly and scale the learned probabilities by 1 - sum p.
  const auto added_logit = [](double row_logsumexp, double p, double p_sum) { return row_logsumexp + std::log(p / (1 - p_sum)); };
  const double eps = options.entry_probability;
  const auto row_logsumexp = [&](int a, int s) {
    const Eigen::Map<const Eigen::MatrixXd> logits(theta.data() + layout.transition_offset() + static_cast<Eigen::Index>(a) * S * S, S, S);
    return LogSumExp<double>(logits.row(s).transpose());
  };
  Eigen::Index learned_strongest = 0;
  action_means_mps2.minCoeff(&learned_strongest);
  constexpr double kFloor = kAddedProbabilityFloor;
  for (int w = 0; w < wide.num_actions; ++w) {
    const int a = w - edit.action_offset;  // the learned action, or -1 for E
    // Into the added states: eps from every learned state under a learned action; E from a learned state:
    // misuse spread over the bands, eps into s_c and s_o, otherwise as the learned strongest brake.
    for (int s = 0; s < S; ++s) {
      if (a >= 0) {
        for (int d : states) out[wide.transition_index(w, s, d)] = added_logit(row_logsumexp(a, s), eps, added * eps);
      } else {
        const int b = static_cast<int>(learned_strongest);
        for (int to = 0; to < S; ++to) out[wide.transition_index(w, s, to)] = theta[layout.transition_index(b, s, to)];
        const double p_sum = options.misuse + (added - B) * eps;
        for (const AddedState& band : edit.near_crash) {
          out[wide.transition_index(w, s, band.state)] = added_logit(row_logsumexp(b, s), options.misuse / B, p_sum);
        }
        for (int d : states) {  // eps into s_c and s_o (the added states after the bands)
          if (d >= S + B) out[wide.transition_index(w, s, d)] = added_logit(row_logsumexp(b, s), eps, p_sum);
        }
      }
    }
    // Escape from added state d with probability e: T[w](d, s) = e q_d(s), T[w](d, d) = 1 - e, none into the
    // other added states.
    const auto write_escape = [&](const AddedState& d, double e) {
      for (int s = 0; s < S; ++s) out[wide.transition_index(w, d.state, s)] = std::log(std::max(e * d.escape_target[s], kFloor));
      for (int other : states) out[wide.transition_index(w, d.state, other)] = std::log(kFloor);
      out[wide.transition_index(w, d.state, d.state)] = std::log(std::max(1 - e, kFloor));
    };
    // Braking leaves a near-crash state: e_w = max_escape * max(0, m_w / m_min).
    for (const AddedState* d : danger_models) write_escape(*d, options.max_escape * std::max(0.0, edit.action_means_mps2[w] / m_min));
    if (!options.opening) continue;
    const AddedState& o = edit.opening;
    if (accelerate) {  // accelerating leaves s_o: e+_w = max_escape * max(0, m_w / m_max)
      write_escape(o, options.max_escape * std::max(0.0, edit.action_means_mps2[w] / m_max));
    } else {  // s_o moves as the mixture q_o of the learned states' edited rows.
      Eigen::VectorXd row = Eigen::VectorXd::Zero(wide.num_states);
      for (int s = 0; s < S; ++s) {
        Eigen::VectorXd logits(wide.num_states);
        for (int to = 0; to < wide.num_states; ++to) logits[to] = out[wide.transition_index(w, s, to)];
        row += o.escape_target[s] * (logits.array() - LogSumExp<double>(logits)).exp().matrix();
      }
      for (int to = 0; to < wide.num_states; ++to) out[wide.transition_index(w, o.state, to)] = std::log(std::max(row[to], kFloor));
    }
  }
  const double least_preferred = theta.segment(layout.preference_offset(), S).minCoeff();
  const double initial_logsumexp = LogSumExp<double>(theta.segment(layout.initial_offset(), S));
  for (int d : states) out[wide.initial_offset() + d] = added_logit(initial_logsumexp, eps, added * eps);
  for (int d : danger_states) out[wide.preference_offset() + d] = least_preferred - options.preference_gap_nats;
  for (const AddedState* d : danger_models) WriteGaussian(wide, *d, out);
  if (options.opening) {
    const Eigen::ArrayXd learned_preferences = theta.segment(layout.preference_offset(), S).array();
    const double top = learned_preferences.maxCoeff();
    out[wide.preference_offset() + edit.opening.state] =
        accelerate ? least_preferred - options.preference_gap_nats
                   : top + std::log((edit.opening.escape_target.array() * (learned_preferences - top).exp()).sum());
    WriteGaussian(wide, edit.opening, out);
  }
  return edit;
}

HeldObservationResponse RespondToHeldObservation(const AidaLayout& layout, const AidaPlan& plan, const Eigen::Vector3d& o_z,
                                                 int steps) {
  const Eigen::VectorXd loglik = ObservationLogDensities(layout, plan, o_z);
  const Eigen::VectorXd likelihood = (loglik.array() - loglik.maxCoeff()).exp().matrix();
  HeldObservationResponse r;
  Eigen::VectorXd prediction = plan.initial;
  for (int t = 0; t < steps; ++t) {
    r.belief = likelihood.cwiseProduct(prediction);
    r.belief /= r.belief.sum();
    const Eigen::VectorXd q = plan.q1().transpose() * r.belief;
    SoftmaxInto(q, r.policy);
    Eigen::Index action = 0;
    r.policy.maxCoeff(&action);
    prediction = plan.transition[action].transpose() * r.belief;
  }
  return r;
}

}  // namespace aida::models
