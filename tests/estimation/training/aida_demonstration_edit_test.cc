// Model editing by demonstration (training/aida_demonstration_edit.h): the demonstrations follow their
// kinematics, only the added parameters are tuned (every learned one bit for bit), and the fine-tuning
// teaches the demonstrated braking.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "models/aida_edit.h"
#include "models/aida_objective.h"
#include "models/aida_plan.h"
#include "training/aida_demonstration_edit.h"

namespace aida::training {
namespace {

class DemonstrationEdit : public ::testing::Test {
 protected:
  void SetUp() override {
    layout_.num_states = 6;
    layout_.num_actions = 4;
    layout_.horizon = 12;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal(0.0, 0.5);
    theta_.resize(layout_.num_parameters());
    for (Eigen::Index k = 0; k < theta_.size(); ++k) theta_[k] = normal(rng);
    theta_.segment(layout_.mean_offset(), static_cast<Eigen::Index>(layout_.num_states) * layout_.obs_dim) *= 2.0;
    scaling_.mean << 20.0, 0.0, 0.0;
    scaling_.sd << 10.0, 2.0, 0.2;
    means_.resize(4);
    means_ << -1.2, -0.3, 0.05, 0.8;
    models::NearCrashEditOptions o;
    o.emergency_brake_mps2 = 7.0;
    o.close_gap_m = 2.5;
    edit_ = models::EditForNearCrash(layout_, theta_, scaling_, means_, o);
    options_.epochs = 40;
    options_.batch_episodes = 8;  // about 10 Adam steps per epoch, as the real data give
    options_.progress = false;
    // "Real" episodes of ordinary following: observations near the learned states, learned actions.
    std::uniform_int_distribution<int> action(1, 4);
    for (int e = 0; e < 20; ++e) {
      models::AidaSequence s;
      s.observations.resize(3, 30);
      for (int t = 0; t < 30; ++t) {
        s.observations.col(t) << normal(rng), normal(rng), normal(rng);
        s.actions.push_back(action(rng));
      }
      training_.push_back(std::move(s));
    }
  }

  Eigen::Vector3d Physical(const Eigen::Vector3d& z) const { return z.cwiseProduct(scaling_.sd) + scaling_.mean; }

  // Action log-likelihood per step of `sequences` under `theta` of the edited layout.
  double LogLikelihood(const Eigen::VectorXd& theta, const std::vector<models::AidaSequence>& sequences) const {
    std::vector<int> all(sequences.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    models::AidaObjective objective(edit_.layout, {1.0});
    const models::AidaObjectiveValue v = objective.Evaluate(theta, models::MakeAidaBatch(sequences, all, edit_.layout.num_actions), nullptr);
    return v.policy_log_likelihood / static_cast<double>(v.num_steps);
  }

  models::AidaLayout layout_;
  Eigen::VectorXd theta_, means_;
  models::InputScaling scaling_;
  models::NearCrashEdit edit_;
  DemonstrationEditOptions options_;
  std::vector<models::AidaSequence> training_;
};

// Braking at |m_0| = 7 m/s^2: the closing speed falls by 0.7 m/s per step to 0 and the gap by the
// trapezoid of the closing speeds; then the hold action (mean nearest 0, here learned 0.05 m/s^2), or the
// brake closer than the close gap (2.5 m), at a constant gap and no closing.
TEST_F(DemonstrationEdit, DemonstrationsBrakeWithTheStrongestActionUntilTheClosingStopsThenHold) {
  const auto demonstrations = NearCrashDemonstrations(edit_, scaling_, options_);
  ASSERT_GT(demonstrations.size(), 20u);
  const int hold = 1 + 2;  // learned action 2 (0.05 m/s^2) after E
  // Every band gets starts from its grid, also the slow-closing band, which holds gaps of a few metres only.
  std::vector<int> per_band(edit_.bands.size(), 0);
  for (const models::AidaSequence& s : demonstrations) {
    const Eigen::Vector3d first = Physical(s.observations.col(0));
    for (std::size_t b = 0; b < edit_.bands.size(); ++b) per_band[b] += edit_.bands[b].Contains(first[0], first[1]) ? 1 : 0;
  }
  for (std::size_t b = 0; b < per_band.size(); ++b) EXPECT_GE(per_band[b], options_.grid) << "band " << b;
  for (const models::AidaSequence& s : demonstrations) {
    const int T = s.num_steps();
    ASSERT_GT(T, options_.hold_steps);
    const Eigen::Vector3d first = Physical(s.observations.col(0));
    const double closing0 = -first[1];
    ASSERT_GT(closing0, 0);
    EXPECT_LT(closing0 * closing0 / (2 * 7.0), first[0] - edit_.region.min_gap_m);  // resolvable
    const bool in_band = edit_.region.Contains(first[0], first[1]);
    const bool close = first[0] <= 2.5 + 1e-9 && closing0 < edit_.region.min_closing_mps;
    EXPECT_TRUE(in_band || close) << "start gap " << first[0] << " closing " << closing0;
    for (int t = 0; t + 1 < T; ++t) {
      const Eigen::Vector3d o = Physical(s.observations.col(t)), next = Physical(s.observations.col(t + 1));
      if (t < T - options_.hold_steps) {
        EXPECT_EQ(s.actions[t], 0);
        const double c = -o[1], c_next = std::max(0.0, c - 0.7);
        EXPECT_NEAR(-next[1], c_next, 1e-9);
        EXPECT_NEAR(next[0], o[0] - 0.05 * (c + c_next), 1e-9);
      } else {
        EXPECT_EQ(s.actions[t], o[0] <= 2.5 ? 0 : hold) << "gap " << o[0];  // the brake stays on closer than the close gap
        EXPECT_NEAR(next[1], 0.0, 1e-12);
        EXPECT_NEAR(next[0], o[0], 1e-9);
      }
    }
    EXPECT_EQ(s.actions.back(), Physical(s.observations.col(T - 1))[0] <= 2.5 ? 0 : hold);
  }
}

TEST_F(DemonstrationEdit, TunesOnlyTheAddedStatesAndTheEmergencyBrakeAndTeachesTheBraking) {
  const models::AidaLayout& w = edit_.layout;
  const Eigen::VectorXd mask = DemonstrationEditMask(layout_, edit_);
  const int added = static_cast<int>(edit_.added_states().size());
  // Added rows under every action, E's rows from the learned states, the added preferences.
  EXPECT_EQ(mask.sum(), w.num_actions * added * w.num_states + layout_.num_states * w.num_states + added);

  const auto demonstrations = NearCrashDemonstrations(edit_, scaling_, options_);
  const Eigen::VectorXd start = UninformedStart(layout_, theta_, edit_, options_.initial_escape);
  const DemonstrationEditResult r = EditByDemonstration(layout_, theta_, edit_, scaling_, training_, {0.2}, options_);
  ASSERT_EQ(r.parameters.size(), w.num_parameters());
  EXPECT_EQ(r.demonstrations, static_cast<int>(demonstrations.size()));
  for (Eigen::Index k = 0; k < mask.size(); ++k) {
    if (mask[k] == 0) {
      ASSERT_EQ(r.parameters[k], start[k]) << "frozen parameter " << k;
    }
  }
  // Frozen means the learned values, bit for bit, at their places in the edited layout.
  const Eigen::VectorXd learned_at = models::Widen(layout_, theta_, w, edit_.action_offset);
  const Eigen::VectorXd is_learned = models::Widen(layout_, Eigen::VectorXd::Ones(theta_.size()), w, edit_.action_offset);
  for (Eigen::Index k = 0; k < is_learned.size(); ++k) {
    if (is_learned[k] != 0) {
      ASSERT_EQ(r.parameters[k], learned_at[k]) << "learned parameter " << k;
    }
  }
  EXPECT_GT((r.parameters - start).cwiseAbs().maxCoeff(), 0.1);
  // The demonstrations' actions, braking first of all, become far more likely than from the uninformed start.
  const double before = LogLikelihood(start, demonstrations), after = LogLikelihood(r.parameters, demonstrations);
  EXPECT_GT(after, before + 0.5) << "before " << before << " after " << after;
  models::AidaPlan plan;
  models::ComputePlan(w, r.parameters.data(), plan);
  double braking = 0;
  for (const models::AidaSequence& s : demonstrations) {
    braking += models::RespondToHeldObservation(w, plan, s.observations.col(0), 1).policy[0] / static_cast<double>(demonstrations.size());
  }
  EXPECT_GT(braking, 0.5);
}

TEST_F(DemonstrationEdit, RefusesOptionsThatMakeNoSense) {
  DemonstrationEditOptions o = options_;
  o.epochs = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = options_;
  o.initial_escape = 1.0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = options_;
  o.grid = 1;
  EXPECT_THROW(NearCrashDemonstrations(edit_, scaling_, o), std::invalid_argument);
}

}  // namespace
}  // namespace aida::training
