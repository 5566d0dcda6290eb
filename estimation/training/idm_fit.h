// Fits of the IDM "ensemble" (DESIGN.md sec. 4): a_t ~ N(IDM(v_t, d_t, dv_t; theta), sigma^2), by Ceres with
// every parameter log-parameterised (positivity) and bounded to a physical range.
//
// One-step fit (the paper's method, `FitIdm`): with one shared sigma the likelihood is maximised by the
// least-squares theta on residuals a_t - max(IDM(.), -v_t / 0.1 s), and sigma^2 is then the mean squared
// residual. The max is the realised acceleration (models::RealisedAcceleration): a car at rest does not
// reverse, so its recorded 0 is no evidence against a rule asking for a brake. Optionally
// robust (Huber or Cauchy loss of scale delta on the residuals): on tracked data a few steps with a tiny gap,
// where (s*/d)^2 explodes, or a differentiated noise spike, can otherwise pull theta onto its bounds.
//
// Trajectory fit (`FitIdmTrajectories`, the field's calibration; Punzo et al. 2021): the IDM follower is
// simulated in closed loop behind each recorded lead from the recorded initial state, with the Frenet
// simulator's kinematics (constant acceleration over a 0.1 s step, stopping within a step rather than
// reversing), and theta minimises the spacing errors sum_t (d_sim,t - d_t)^2 over all episodes (the spacing
// RMSE); the simulated gap is floored at 0.1 m inside the IDM so an overlap stays finite. sigma is then the
// robust one-step residual scale of the fitted theta (1.4826 MAD; the ensemble's noise): on tracked data the
// RMS is dominated by the few steps at near-zero gaps (measured on the stop-and-go scenario: RMS 704 m/s^2).
// Robust one-step fits take the same robust sigma.
//
// Standard errors: Ceres' covariance of the log-parameters scaled by the residual variance, mapped to natural
// units by the delta method (se = theta se_log). For robust losses and for the trajectory fit (whose spacing
// errors are autocorrelated) they assume independent Gaussian residuals and are optimistic.
#pragma once

#include <string>
#include <vector>

#include "models/idm.h"

namespace aida::training {

struct IdmSample {
  double speed_mps, gap_m, rel_speed_mps, accel_mps2;
};

// One recorded car-following episode for the trajectory fit, at 0.1 s steps: the ego's initial speed and
// Frenet position, the recorded gaps and lead speeds.
struct IdmTrajectory {
  std::vector<double> ego_s_m, gap_m, lead_speed_mps;  // per step
  double initial_speed_mps = 0;
};

enum class IdmLoss { kGaussian, kHuber, kCauchy };

struct IdmFitOptions {
  models::IdmParameters initial;
  IdmLoss loss = IdmLoss::kGaussian;
  double loss_scale = 1.0;  // delta of Huber or Cauchy, in the residual's unit (m/s^2; m for trajectories)
};

struct IdmFitResult {
  models::IdmParameters parameters;
  models::IdmParameters standard_errors;  // same fields, natural units
  double noise_sd_mps2 = 0;               // sigma: one-step residual SD (robust scale; see above)
  double mean_log_likelihood = 0;         // per sample, one-step Gaussian
  double spacing_rmse_m = 0;              // trajectory fit only
  std::vector<std::string> on_bounds;     // parameters that ended on a bound ("v0", "tau", "d0", "a_max", "b")
  bool converged = false;
  bool covariance_ok = false;
  int iterations = 0;
};

// Bounds: v0 0.5..60 m/s, tau 0.05..10 s, d0 0.01..20 m, a_max 0.01..10, b 0.05..20. Threads: 1 (the protocol
// parallelises over seeds).
IdmFitResult FitIdm(const std::vector<IdmSample>& samples, const IdmFitOptions& options = {});
IdmFitResult FitIdmTrajectories(const std::vector<IdmTrajectory>& trajectories, const std::vector<IdmSample>& samples,
                                const IdmFitOptions& options = {});

// The follower's gap along `t` when IDM(p) drives it behind the recorded lead (what the trajectory fit
// compares with t.gap_m).
std::vector<double> SimulateIdmGaps(const IdmTrajectory& t, const models::IdmParameters& p);

// "gaussian", "huber:DELTA", "cauchy:DELTA" (DELTA > 0); InputError naming `field` otherwise.
IdmFitOptions ParseIdmLoss(const std::string& spec, const std::string& field);

}  // namespace aida::training
