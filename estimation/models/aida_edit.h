// Model editing of a trained AIDA for near-crash observations (paper Sec. VI: "editing the AIDA's learned
// environment dynamics model ... to properly recognize near-crash observation signals"), done directly on
// the interpretable structure: near-crash states s* (one per band of closing speed) and optionally a
// close-gap state s_c are added, and every learned parameter is kept bit for bit.
//
// Why new states: a crash-free dataset has no near-crash observations, so the learned Gaussians reach
// them only with their tails and the belief lands on whichever learned state's tail is widest, whose policy
// was learned elsewhere (the paper's Fig. 11 belief "did not further respond to increasing tau^-1").
//
// The edit, with S learned states, actions a with mean accelerations m_a, and m_min = min_a m_a < 0, for
// one near-crash state s* (each band's state and s_c are built the same way from their own regions):
//   observation   O(.|s*) = N(mu*, Sigma*) in the flow's base space, the moments of the near-crash region
//                 (closing at dv <= -min_closing with time to collision d / -dv <= max_ttc) mapped through
//                 the learned flow;
//   bands         optionally B near-crash states s*_b instead of one, each for a band of closing speed
//                 (equal widths in log closing speed), each with its band's moments: a Gaussian over the
//                 whole region is the widest of all states, so it also wins observations far outside the
//                 region that the learned states explain even worse (measured: an edited AIDA kept braking
//                 at -7 m/s^2 to a standstill after its leader pulled away at +2.4 m/s, 3.7 sd from s*'s
//                 mean closing of 10 m/s); a band's Gaussian is narrower in dv and lets go once it opens;
//   entry         T[a](s, s*) = eps for every learned s and action a and every added state (the learned
//                 rows scaled by 1 - n eps for n added states: their logits are unchanged, one logit
//                 log(eps / (1 - n eps)) + logsumexp(row) is added per added state).
//                 With the prediction p(s*) ~ eps, the belief moves to s* exactly when
//                 O(o|s*) eps > sum_s O(o|s) p(s): when the learned states explain o (1 / eps) times worse;
//   escape        T[a](s*, s) = e_a q(s) over learned s and T[a](s*, s*) = 1 - e_a, with
//                 e_a = max_escape * max(0, m_a / m_min): braking harder leaves the near-crash state sooner,
//                 back to q, the learned states that explain the region (its mean posterior under a
//                 uniform prior);
//   preference    log P~(s*) = min_s log P~(s) - preference_gap (a logit added), so staying costs
//                 preference_gap nats per step more than the worst learned state, and the expected free
//                 energy makes the strongest brake the best action in s*;
//   prior         p_0(s*) ~ eps (a logit added);
//   emergency     optionally one more action E, first in the action order (the discretisation sorts by
//   brake         mean), with mean -emergency_brake: a crash-free dataset's strongest braking component is
//                 often far weaker than a near-crash needs (the default data's: -1.2 m/s^2). From s* it
//                 escapes with max_escape (it is m_min now); from a learned state s it leads to s* with
//                 probability misuse and otherwise as the learned strongest brake (logits copied), so an
//                 emergency stop where none is needed is itself dangerous and the learned states' policies
//                 keep (almost) no mass on it.
//   close gap     optionally a second state s_c of the same kind (entry eps, escape by braking, preference and
//                 prior as s*) for gaps below close_gap_m that are not opening and close slower than the
//                 region's min_closing: closer than the demonstrations ever were (aida edit takes their 0.1 %
//                 gap quantile). A crash-free dataset has no standstill this close, so the learned policy
//                 there is its nearest states', which creep (measured on the merging scenario: 13 of 14
//                 primary contacts of an edited AIDA were cars creeping at 0.03-0.5 m/s into a standing
//                 leader); in s_c braking is optimal, so the car holds until the leader pulls away (dv > 0).
//   opening       optionally a state s_o for a leader pulling away at the region's gaps and speeds: gaps in
//                 [min_gap, max_gap], opening (dv > 0) at min_closing to max_closing, tau^-1 from them, with no
//                 boundary (a faster car cutting in close, or pulling away farther ahead). A crash-free dataset has
//                 few such observations, and without s_o the belief lands on the fastest-closing band, the
//                 widest Gaussian left (measured on the merging scenario: b = 1.00 in that band for a car 8 m
//                 behind a leader pulling away at 9 m/s, braking at the emergency brake for 2 s; 787 such
//                 episodes over 9 seeds). With the region only mirrored (its TTC boundary kept) the band still
//                 took leaders pulling away at 6-9 m/s 57-60 m ahead (20 episodes on seed 9; the whole box: 0).
//                 s_o is no danger state. How it responds (`opening_response`):
//                 accelerate  (the default) it is left by accelerating, the mirror of the near-crash escape:
//                               T[w](s_o, s) = e+_w q_o(s),  T[w](s_o, s_o) = 1 - e+_w,
//                               e+_w = max_escape * max(0, m_w / m_max),  m_max = max_w m_w > 0,
//                             with the near-crash states' preference, so the strongest learned acceleration is
//                             the best action in s_o: the gap opens, and the car follows as a driver approaching
//                             the free road (measured on the default data: with `learned`, below, the policy in
//                             s_o brakes at -0.52 m/s^2 over the whole opening region, and a standing car behind a
//                             queue's leader driving off held; the demonstrators at the data's edge, opening at
//                             2-5 m/s, accelerated at +0.32-0.36 m/s^2);
//                 learned     it behaves as the learned states that explain its region, q_o,
//                               T[w](s_o, .) = sum_s q_o(s) T[w](s, .)   (the edited rows, entry into every added state included),
//                               log P~(s_o)   = log sum_s q_o(s) P~(s)    (in logits: a log-sum-exp),
//                             so its expected free energy is (up to the risk term's non-linearity) theirs.
//                 Entry and prior are eps, as the others'.
// Everything else (learned transitions, preferences, prior, Gaussians, flow) keeps its learned values;
// the learned probabilities change only by the renormalisation (factors 1 - eps and the added logit).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "models/agent.h"
#include "models/aida_layout.h"
#include "models/aida_plan.h"

namespace aida::models {

// Near-crash observations: closing (dv <= -min_closing_mps, up to max_closing_mps) at a gap in
// [min_gap_m, max_gap_m] that is within the trigger's boundary d_max(closing):
//   time to collision      d / closing <= max_ttc_s,              d_max = max_ttc_s * closing;
//   required deceleration  closing^2 / (2 d) >= min_drac_mps2,     d_max = closing^2 / (2 min_drac_mps2):
//                          the constant deceleration that stops the approach to a lead holding its speed
//                          just at the lead (DRAC). With min_drac_mps2 = 0 the edit sets it to the learned
//                          strongest brake's magnitude: the region is exactly where the learned actions
//                          can no longer avoid the contact.
enum class NearCrashTrigger { kTimeToCollision, kRequiredDeceleration };

struct NearCrashRegion {
  NearCrashTrigger trigger = NearCrashTrigger::kTimeToCollision;
  double max_ttc_s = 2.0;
  double min_drac_mps2 = 0;
  double min_gap_m = 0.2, max_gap_m = 40.0;
  double min_closing_mps = 0.5, max_closing_mps = 15.0;
  double lead_width_m = 1.8;  // W of the looming term tau^-1
  double BoundaryGap(double closing_mps) const;  // d_max(closing), the largest gap of the region at that closing speed
  // Contains (d, dv) (tau^-1 follows from them).
  bool Contains(double gap_m, double rel_speed_mps) const;
  std::string Describe() const;  // "TTC <= 2 s" or "DRAC >= 1.2 m/s^2"
};

// Physical (gap_m, rel_speed_mps, tau_inv_per_s) of a regular grid over the region (columns), `n` x `n`
// points in (gap, closing speed) of which those inside are kept.
Eigen::Matrix3Xd NearCrashObservations(const NearCrashRegion& region, int n);

// The opening region's grid: gap in [min_gap, max_gap] and opening speed dv in [min_closing, max_closing],
// n x n points (no boundary).
Eigen::Matrix3Xd OpeningObservations(const NearCrashRegion& region, int n);

// The close-gap region's grid: gap in [0, close_gap_m] and closing speed in [0, region.min_closing_mps],
// n x n points.
Eigen::Matrix3Xd CloseGapObservations(const NearCrashRegion& region, double close_gap_m, int n);

// How the opening state s_o responds (above).
enum class OpeningResponse { kAccelerate, kLearned };

struct NearCrashEditOptions {
  NearCrashRegion region;
  double entry_probability = 1e-3;  // eps
  double preference_gap_nats = 10;  // log P~(s*) below the least preferred learned state
  double max_escape = 0.5;          // e_a of the strongest brake
  double variance_floor = 0.05;     // per-dimension floor of Sigma* (base space, z-units squared)
  double emergency_brake_mps2 = 0;  // > 0: add the action E with mean -emergency_brake_mps2
  double misuse = 0.5;              // T[E](s, s*) of a learned state s
  double close_gap_m = 0;           // > 0: add the close-gap state s_c for gaps below this
  int near_crash_bands = 3;         // near-crash states, one per band of closing speed (equal in log closing speed)
  bool opening = true;              // add the opening state s_o (a leader pulling away at the region's gaps and speeds)
  OpeningResponse opening_response = OpeningResponse::kAccelerate;
  void Validate() const;            // throws std::invalid_argument naming the option
};

// The least probability the edit writes into a transition row (logits log(1e-12), not -inf, so the softmax
// stays finite); also the demonstration edit's (training/aida_demonstration_edit.h).
inline constexpr double kAddedProbabilityFloor = 1e-12;

// An added state's observation model and where braking out of it lands.
struct AddedState {
  int state = -1;                  // its index in the edited layout (-1: not added)
  Eigen::Vector3d base_mean;       // mu (base space)
  Eigen::Matrix3d base_covariance;
  Eigen::VectorXd escape_target;   // q over the learned states (s_o's: the states it moves as)
  int num_region_points = 0;       // grid points the moments were computed from
};

struct NearCrashEdit {
  NearCrashRegion region;       // the options' region with min_drac_mps2 resolved
  AidaLayout layout;            // the learned layout with one or two more states (and one more action, with E)
  Eigen::VectorXd parameters;   // theta of `layout`
  int danger_state = 0;         // s* = the learned S (the first band's)
  int action_offset = 0;        // 1 with E (action 0), else 0: learned action a is action a + action_offset
  Eigen::VectorXd action_means_mps2;  // of `layout` (E first when added)
  std::vector<AddedState> near_crash;       // s*_1..s*_B (states S..S+B-1), slowest closing band first
  std::vector<NearCrashRegion> bands;       // their regions
  AddedState close_gap;         // s_c (state S + B) when close_gap_m > 0, else state -1
  double close_gap_m = 0;       // its gap bound (the options')
  AddedState opening;           // s_o (the last state) when added, else state -1
  // The near-crash states' indices (the bands', then s_c when added): the states braking is made optimal in.
  // s_o is not one of them.
  std::vector<int> added_states() const;
};

// The edit above. `scaling` z-scores physical observations as the model's inputs; `action_means_mps2` are
// m_a. Requires full or diagonal covariance (a tied covariance has no per-state block to set), obs_dim 3,
// at least one braking action (m_min < 0) and, for s_o accelerating, one accelerating action (m_max > 0);
// throws std::invalid_argument otherwise.
NearCrashEdit EditForNearCrash(const AidaLayout& layout, const Eigen::VectorXd& theta, const InputScaling& scaling,
                               const Eigen::VectorXd& action_means_mps2, const NearCrashEditOptions& options);

// theta of `layout` re-laid out for `wider` (num_states + 1, and num_actions + action_offset with the new
// action first): every learned value at its new place, the new entries zero.
Eigen::VectorXd Widen(const AidaLayout& layout, const Eigen::VectorXd& theta, const AidaLayout& wider, int action_offset);

// The agent's response to holding observation `o_z` (z-scored): the filter run `steps` steps from the
// prior p_0 on o_z with the most probable action fed back each step. Returns the final belief and policy.
struct HeldObservationResponse {
  Eigen::VectorXd belief, policy;
};
HeldObservationResponse RespondToHeldObservation(const AidaLayout& layout, const AidaPlan& plan, const Eigen::Vector3d& o_z,
                                                 int steps);

}  // namespace aida::models
