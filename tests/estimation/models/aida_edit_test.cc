// The near-crash edit of a trained AIDA (models/aida_edit.h): learned parameters bit for bit, the edit's
// probabilities exactly as specified, harder braking on the near-crash grid and (almost) nothing else changed.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>

#include "models/aida_edit.h"
#include "models/aida_plan.h"

namespace aida::models {
namespace {

struct Case {
  CovarianceType covariance;
  int flow_hidden;
  double emergency_brake_mps2;
  NearCrashTrigger trigger = NearCrashTrigger::kTimeToCollision;
  int bands = 3;
  double close_gap_m = 0;
  bool opening = true;
  OpeningResponse opening_response = OpeningResponse::kAccelerate;
};

class AidaEditTest : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    layout_.num_states = 6;
    layout_.num_actions = 4;
    layout_.horizon = 12;
    layout_.covariance = GetParam().covariance;
    layout_.flow_hidden = GetParam().flow_hidden;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal(0.0, 0.5);
    theta_.resize(layout_.num_parameters());
    for (Eigen::Index k = 0; k < theta_.size(); ++k) theta_[k] = normal(rng);
    // Learned states spread over ordinary following (z within about +-1.5), flow near the identity.
    theta_.segment(layout_.mean_offset(), static_cast<Eigen::Index>(layout_.num_states) * layout_.obs_dim) *= 2.0;
    if (layout_.has_flow()) theta_.tail(layout_.num_flow()) *= 0.2;
    scaling_.mean << 20.0, 0.0, 0.0;
    scaling_.sd << 10.0, 2.0, 0.2;
    means_.resize(4);
    means_ << -1.2, -0.3, 0.2, 0.8;
    options_.emergency_brake_mps2 = GetParam().emergency_brake_mps2;
    options_.region.trigger = GetParam().trigger;
    options_.near_crash_bands = GetParam().bands;
    options_.close_gap_m = GetParam().close_gap_m;
    options_.opening = GetParam().opening;
    options_.opening_response = GetParam().opening_response;
    edit_ = EditForNearCrash(layout_, theta_, scaling_, means_, options_);
    ComputePlan(layout_, theta_.data(), before_);
    ComputePlan(edit_.layout, edit_.parameters.data(), after_);
  }

  // Index of transition logit (from, to) of action a (column-major S x S per action).
  static Eigen::Index Logit(const AidaLayout& l, int a, int from, int to) {
    return l.transition_offset() + static_cast<Eigen::Index>(a) * l.num_states * l.num_states +
           static_cast<Eigen::Index>(to) * l.num_states + from;
  }

  AidaLayout layout_;
  Eigen::VectorXd theta_, means_;
  InputScaling scaling_;
  NearCrashEditOptions options_;
  NearCrashEdit edit_;
  AidaPlan before_, after_;
};

TEST_P(AidaEditTest, EveryLearnedParameterIsKeptBitForBit) {
  const int S = layout_.num_states, D = layout_.obs_dim, off = edit_.action_offset;
  const AidaLayout& w = edit_.layout;
  ASSERT_EQ(w.num_states, S + static_cast<int>(edit_.added_states().size()) + (GetParam().opening ? 1 : 0));
  ASSERT_EQ(w.num_actions, layout_.num_actions + off);
  ASSERT_EQ(edit_.parameters.size(), w.num_parameters());
  for (int a = 0; a < layout_.num_actions; ++a) {
    for (int from = 0; from < S; ++from) {
      for (int to = 0; to < S; ++to) EXPECT_EQ(edit_.parameters[Logit(w, a + off, from, to)], theta_[Logit(layout_, a, from, to)]);
    }
  }
  for (int s = 0; s < S; ++s) {
    EXPECT_EQ(edit_.parameters[w.preference_offset() + s], theta_[layout_.preference_offset() + s]);
    EXPECT_EQ(edit_.parameters[w.initial_offset() + s], theta_[layout_.initial_offset() + s]);
  }
  EXPECT_EQ(edit_.parameters.segment(w.mean_offset(), S * D), theta_.segment(layout_.mean_offset(), S * D));
  const Eigen::Index cholesky = static_cast<Eigen::Index>(S) * layout_.cholesky_block_size();
  EXPECT_EQ(edit_.parameters.segment(w.cholesky_offset(), cholesky), theta_.segment(layout_.cholesky_offset(), cholesky));
  EXPECT_EQ(edit_.parameters.tail(w.num_flow()), theta_.tail(layout_.num_flow()));
}

TEST_P(AidaEditTest, TheEditsProbabilitiesAreThoseSpecified) {
  const int S = layout_.num_states, off = edit_.action_offset;
  const std::vector<int> added = edit_.added_states();
  const int bands = GetParam().bands;
  ASSERT_EQ(static_cast<int>(added.size()), bands + (GetParam().close_gap_m > 0 ? 1 : 0));
  const int opening = edit_.opening.state;
  ASSERT_EQ(opening >= 0, GetParam().opening);
  std::vector<int> every_added = added;
  if (opening >= 0) every_added.push_back(opening);
  ASSERT_EQ(edit_.layout.num_states, S + static_cast<int>(every_added.size()));
  const double eps = options_.entry_probability, n = static_cast<double>(every_added.size());
  const double m_min = edit_.action_means_mps2.minCoeff();
  for (int a = 0; a < layout_.num_actions; ++a) {
    const Eigen::MatrixXd& t = after_.transition[a + off];
    for (int s = 0; s < S; ++s) {
      for (int d : every_added) EXPECT_NEAR(t(s, d), eps, 1e-12);
      // The learned rows are scaled by 1 - n eps, nothing else.
      for (int to = 0; to < S; ++to) EXPECT_NEAR(t(s, to), (1 - n * eps) * before_.transition[a](s, to), 1e-12);
    }
    // Escape from every added state in proportion to the braking (learned action a has mean means_[a]),
    // never into another added state.
    for (int d : added) {
      EXPECT_NEAR(1 - t(d, d), options_.max_escape * std::max(0.0, means_[a] / m_min), 1e-9);
      for (int other : every_added) {
        if (other != d) {
          EXPECT_LT(t(d, other), 1e-9);
        }
      }
    }
  }
  if (opening >= 0) {
    const Eigen::VectorXd& q = edit_.opening.escape_target;
    ASSERT_EQ(q.size(), S);
    EXPECT_NEAR(q.sum(), 1.0, 1e-12);
    EXPECT_NEAR(after_.initial[opening], eps, 1e-12);
    if (GetParam().opening_response == OpeningResponse::kAccelerate) {
      // s_o is left for q_o in proportion to the acceleration, under every action (E included), never into
      // another added state; its preference is the near-crash states'.
      const double m_max = edit_.action_means_mps2.maxCoeff();
      for (int w = 0; w < edit_.layout.num_actions; ++w) {
        const Eigen::MatrixXd& t = after_.transition[w];
        const double e_up = options_.max_escape * std::max(0.0, edit_.action_means_mps2[w] / m_max);
        EXPECT_NEAR(1 - t(opening, opening), e_up, 1e-9) << "action " << w;
        for (int s = 0; s < S; ++s) EXPECT_NEAR(t(opening, s), std::max(e_up * q[s], 1e-12), 1e-10) << "action " << w;  // the floors renormalised
        for (int other : added) EXPECT_LT(t(opening, other), 1e-9);
      }
      EXPECT_NEAR(after_.log_preference[opening] - after_.log_preference.head(S).minCoeff(), -options_.preference_gap_nats, 1e-9);
    } else {
      // s_o moves as the mixture q_o of the learned states' edited rows, under every action (E included), and
      // its preference is their q_o-mixture.
      for (int w = 0; w < edit_.layout.num_actions; ++w) {
        const Eigen::MatrixXd& t = after_.transition[w];
        const Eigen::RowVectorXd mixture = q.transpose() * t.topRows(S);
        for (int to = 0; to < edit_.layout.num_states; ++to) EXPECT_NEAR(t(opening, to), std::max(mixture[to], 1e-12), 1e-12) << "action " << w;
      }
      EXPECT_NEAR(std::exp(after_.log_preference[opening]), q.dot(after_.log_preference.head(S).array().exp().matrix()), 1e-12);
    }
  }
  if (off > 0) {
    EXPECT_DOUBLE_EQ(edit_.action_means_mps2[0], -options_.emergency_brake_mps2);
    for (int s = 0; s < S; ++s) {
      for (int b = 0; b < bands; ++b) EXPECT_NEAR(after_.transition[0](s, S + b), options_.misuse / bands, 1e-12);
      if (edit_.close_gap.state >= 0) {
        EXPECT_NEAR(after_.transition[0](s, edit_.close_gap.state), eps, 1e-12);
      }
    }
    for (int d : added) EXPECT_NEAR(1 - after_.transition[0](d, d), options_.max_escape, 1e-10);  // the floors (1e-12) into the other added states
  }
  const double least_preferred = before_.log_preference.minCoeff();
  for (int d : added) {
    EXPECT_NEAR(after_.log_preference[d] - after_.log_preference.head(S).minCoeff(), -options_.preference_gap_nats, 1e-9);
    EXPECT_NEAR(after_.initial[d], eps, 1e-12);
  }
  // The learned preferences keep their ratios: each log P~(s) moves by log(1 - sum over the added states of P~(d)).
  double added_mass = 0;
  for (int d : every_added) added_mass += std::exp(after_.log_preference[d]);
  for (int s = 0; s < S; ++s) EXPECT_NEAR(after_.log_preference[s] - before_.log_preference[s], std::log(1 - added_mass), 1e-9) << "state " << s;
  EXPECT_NEAR(after_.log_preference.head(S).minCoeff() - std::log(1 - added_mass), least_preferred, 1e-9);
}

// The bands split the near-crash region's closing speeds into B ranges of equal log width, each its
// own state; the close-gap state holds gaps below close_gap_m that close slower than min_closing.
TEST_P(AidaEditTest, TheBandsTileTheClosingSpeedsAndTheCloseGapHoldsTheCar) {
  const NearCrashRegion& r = edit_.region;
  ASSERT_EQ(static_cast<int>(edit_.bands.size()), GetParam().bands);
  EXPECT_NEAR(edit_.bands.front().min_closing_mps, r.min_closing_mps, 1e-12);
  EXPECT_NEAR(edit_.bands.back().max_closing_mps, r.max_closing_mps, 1e-9);
  for (std::size_t b = 1; b < edit_.bands.size(); ++b) {
    EXPECT_NEAR(edit_.bands[b].min_closing_mps, edit_.bands[b - 1].max_closing_mps, 1e-12);
    EXPECT_NEAR(std::log(edit_.bands[b].max_closing_mps / edit_.bands[b].min_closing_mps),
                std::log(edit_.bands[0].max_closing_mps / edit_.bands[0].min_closing_mps), 1e-9);
  }
  if (edit_.close_gap.state < 0) return;
  // The close-gap region's mean observation, held: the belief is the close-gap state's and the strongest
  // brake (action 0: E, or the learned strongest) is (nearly) certain.
  const Eigen::Matrix3Xd close = CloseGapObservations(r, GetParam().close_gap_m, 10);
  const Eigen::Vector3d z = (close.rowwise().mean() - scaling_.mean).cwiseQuotient(scaling_.sd);
  const auto held = RespondToHeldObservation(edit_.layout, after_, z, 10);
  EXPECT_GT(held.belief[edit_.close_gap.state], 0.5);
  EXPECT_GT(held.policy[0], 0.95);
}

TEST_P(AidaEditTest, NearCrashObservationsMakeItBrakeHarderAndLearnedStatesKeepTheirPolicies) {
  const Eigen::Matrix3Xd grid = NearCrashObservations(edit_.region, 25);
  ASSERT_GT(grid.cols(), 100);
  int harder = 0, in_danger = 0;
  for (Eigen::Index k = 0; k < grid.cols(); ++k) {
    const Eigen::Vector3d z = (grid.col(k) - scaling_.mean).cwiseQuotient(scaling_.sd);
    const auto b = RespondToHeldObservation(layout_, before_, z, 10);
    const auto a = RespondToHeldObservation(edit_.layout, after_, z, 10);
    harder += a.policy.dot(edit_.action_means_mps2) < b.policy.dot(means_) - 0.2 ? 1 : 0;
    double danger = 0;
    for (int d : edit_.added_states()) danger += a.belief[d];
    in_danger += danger > 0.5 ? 1 : 0;
  }
  EXPECT_GE(harder, 0.9 * static_cast<double>(grid.cols()));
  EXPECT_GE(in_danger, 0.9 * static_cast<double>(grid.cols()));
  // In every added state itself the strongest brake is (nearly) certain.
  for (int d : edit_.added_states()) {
    Eigen::VectorXd q = after_.q1().row(d).transpose();
    q = (q.array() - q.maxCoeff()).exp().matrix();
    EXPECT_GT(q[0] / q.sum(), 0.95) << "state " << d;
  }
  // The learned states' own policies barely move, and give the emergency brake no mass.
  const int off = edit_.action_offset;
  for (int s = 0; s < layout_.num_states; ++s) {
    Eigen::VectorXd pb = before_.q1().row(s).transpose(), pa = after_.q1().row(s).transpose();
    pb = (pb.array() - pb.maxCoeff()).exp().matrix();
    pa = (pa.array() - pa.maxCoeff()).exp().matrix();
    pb /= pb.sum();
    pa /= pa.sum();
    EXPECT_LT((pa.tail(layout_.num_actions) - pb).cwiseAbs().maxCoeff(), 0.02) << "state " << s;
    if (off > 0) {
      EXPECT_LT(pa[0], 1e-3) << "state " << s;
    }
  }
}

// A leader pulling away at the region's gaps and speeds: with s_o the belief stays out of the near-crash
// states; without s_o, held on the same grid, the near-crash states take more of it. In s_o the strongest
// acceleration is (nearly) certain (accelerate), or s_o's policy is that of the belief q_o over the learned
// states it moves as (learned).
TEST_P(AidaEditTest, ALeaderPullingAwayFastIsNoNearCrash) {
  const Eigen::Matrix3Xd grid = OpeningObservations(edit_.region, 25);
  ASSERT_GT(grid.cols(), 100);
  EXPECT_TRUE((grid.row(1).array() > 0).all() && (grid.row(2).array() > 0).all());  // opening: dv > 0, tau^-1 > 0
  NearCrashEditOptions without = options_;
  without.opening = false;
  const NearCrashEdit plain = EditForNearCrash(layout_, theta_, scaling_, means_, without);
  AidaPlan plain_plan;
  ComputePlan(plain.layout, plain.parameters.data(), plain_plan);
  const int o = edit_.opening.state;
  double danger_with = 0, danger_without = 0;
  int in_opening = 0, accelerating = 0;
  for (Eigen::Index k = 0; k < grid.cols(); ++k) {
    const Eigen::Vector3d z = (grid.col(k) - scaling_.mean).cwiseQuotient(scaling_.sd);
    const auto with_opening = RespondToHeldObservation(edit_.layout, after_, z, 10);
    const auto without_opening = RespondToHeldObservation(plain.layout, plain_plan, z, 10);
    for (int d : edit_.added_states()) danger_with += with_opening.belief[d] / static_cast<double>(grid.cols());
    for (int d : plain.added_states()) danger_without += without_opening.belief[d] / static_cast<double>(grid.cols());
    if (o >= 0 && with_opening.belief[o] > 0.5) {
      ++in_opening;
      accelerating += with_opening.policy.dot(edit_.action_means_mps2) > 0.9 * means_.maxCoeff() ? 1 : 0;
    }
  }
  if (!GetParam().opening) return;
  EXPECT_LT(danger_with, 0.1);
  EXPECT_GT(danger_without, danger_with);
  const auto softmax = [](Eigen::VectorXd v) {
    v = (v.array() - v.maxCoeff()).exp().matrix();
    return Eigen::VectorXd(v / v.sum());
  };
  const Eigen::VectorXd own = softmax(after_.q1().row(o).transpose());
  if (edit_.action_offset > 0) {
    EXPECT_LT(own[0], 1e-3);  // no emergency brake
  }
  if (GetParam().opening_response == OpeningResponse::kAccelerate) {
    EXPECT_GT(own[edit_.layout.num_actions - 1], 0.95) << own.transpose();  // the strongest acceleration (actions sorted by mean)
    ASSERT_GT(in_opening, 0);
    EXPECT_EQ(accelerating, in_opening);
    return;
  }
  const int S = layout_.num_states;
  Eigen::VectorXd mixed = Eigen::VectorXd::Zero(edit_.layout.num_states);
  mixed.head(S) = edit_.opening.escape_target;
  const Eigen::VectorXd of_mixture = softmax(after_.q1().transpose() * mixed);
  EXPECT_LT((own - of_mixture).cwiseAbs().maxCoeff(), 0.05) << own.transpose() << " vs " << of_mixture.transpose();
}

INSTANTIATE_TEST_SUITE_P(Layouts, AidaEditTest,
                         ::testing::Values(Case{CovarianceType::kFull, 0, 0.0}, Case{CovarianceType::kFull, 0, 7.0},
                                           Case{CovarianceType::kDiagonal, 0, 7.0}, Case{CovarianceType::kFull, 5, 7.0},
                                           Case{CovarianceType::kFull, 0, 7.0, NearCrashTrigger::kTimeToCollision, 1},
                                           Case{CovarianceType::kFull, 5, 7.0, NearCrashTrigger::kTimeToCollision, 3, 2.5},
                                           Case{CovarianceType::kDiagonal, 0, 0.0, NearCrashTrigger::kTimeToCollision, 3, 2.5},
                                           Case{CovarianceType::kFull, 5, 7.0, NearCrashTrigger::kRequiredDeceleration},
                                           Case{CovarianceType::kDiagonal, 0, 7.0, NearCrashTrigger::kRequiredDeceleration},
                                           Case{CovarianceType::kFull, 5, 7.0, NearCrashTrigger::kTimeToCollision, 3, 2.5, false},
                                           Case{CovarianceType::kFull, 5, 7.0, NearCrashTrigger::kTimeToCollision, 3, 2.5, true,
                                                OpeningResponse::kLearned},
                                           Case{CovarianceType::kDiagonal, 0, 0.0, NearCrashTrigger::kTimeToCollision, 3, 0, true,
                                                OpeningResponse::kLearned}),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           const Case& c = param_info.param;
                           return std::string(c.covariance == CovarianceType::kFull ? "Full" : "Diagonal") + "Flow" +
                                  std::to_string(c.flow_hidden) + (c.emergency_brake_mps2 > 0 ? "Emergency" : "Learned") +
                                  (c.trigger == NearCrashTrigger::kTimeToCollision ? "Ttc" : "Drac") + std::to_string(c.bands) + "Bands" +
                                  (c.close_gap_m > 0 ? "CloseGap" : "") + (c.opening ? "" : "NoOpening") +
                                  (c.opening_response == OpeningResponse::kLearned ? "LearnedOpening" : "");
                         });

TEST(AidaEdit, RefusesWhatItCannotEdit) {
  AidaLayout layout;
  layout.num_states = 3;
  layout.num_actions = 2;
  layout.horizon = 4;
  const Eigen::VectorXd theta = Eigen::VectorXd::Zero(layout.num_parameters());
  InputScaling scaling;
  Eigen::VectorXd means(2);
  means << -1.0, 1.0;
  NearCrashEditOptions o;
  EXPECT_NO_THROW(EditForNearCrash(layout, theta, scaling, means, o));
  AidaLayout tied = layout;
  tied.covariance = CovarianceType::kTied;
  EXPECT_THROW(EditForNearCrash(tied, Eigen::VectorXd::Zero(tied.num_parameters()), scaling, means, o), std::invalid_argument);
  Eigen::VectorXd no_brake(2);
  no_brake << 0.0, 1.0;
  EXPECT_THROW(EditForNearCrash(layout, theta, scaling, no_brake, o), std::invalid_argument);
  // Without an accelerating action the opening state cannot be left by accelerating; it can still move as
  // the learned states, or be left out.
  Eigen::VectorXd no_acceleration(2);
  no_acceleration << -1.0, 0.0;
  EXPECT_THROW(EditForNearCrash(layout, theta, scaling, no_acceleration, o), std::invalid_argument);
  NearCrashEditOptions learned_opening = o, no_opening = o;
  learned_opening.opening_response = OpeningResponse::kLearned;
  no_opening.opening = false;
  EXPECT_NO_THROW(EditForNearCrash(layout, theta, scaling, no_acceleration, learned_opening));
  EXPECT_NO_THROW(EditForNearCrash(layout, theta, scaling, no_acceleration, no_opening));
  NearCrashEditOptions weak = o;
  weak.emergency_brake_mps2 = 0.5;  // weaker than the learned -1
  EXPECT_THROW(EditForNearCrash(layout, theta, scaling, means, weak), std::invalid_argument);
  for (auto bad : {&NearCrashEditOptions::entry_probability, &NearCrashEditOptions::max_escape, &NearCrashEditOptions::misuse}) {
    NearCrashEditOptions b = o;
    b.*bad = 0.0;
    EXPECT_THROW(b.Validate(), std::invalid_argument);
  }
  NearCrashEditOptions nan_ttc = o;
  nan_ttc.region.max_ttc_s = std::nan("");
  EXPECT_THROW(nan_ttc.Validate(), std::invalid_argument);
  NearCrashEditOptions negative_drac = o;
  negative_drac.region.min_drac_mps2 = -1.0;
  EXPECT_THROW(negative_drac.Validate(), std::invalid_argument);
}

TEST(AidaEdit, TheRequiredDecelerationRegionIsWhereTheLearnedBrakeNoLongerAvoidsTheContact) {
  // DRAC = closing^2 / (2 d): the constant braking that stops the approach just at a lead holding its speed.
  NearCrashRegion r;
  r.trigger = NearCrashTrigger::kRequiredDeceleration;
  r.min_drac_mps2 = 1.2;
  EXPECT_TRUE(r.Contains(14.0, -6.0));    // 36 / 28 = 1.29 m/s^2 (TTC 2.3 s: outside the TTC region)
  EXPECT_FALSE(r.Contains(16.0, -6.0));   // 1.125 m/s^2
  EXPECT_FALSE(r.Contains(1.0, -1.2));    // 0.72 m/s^2 (TTC 0.8 s: inside the TTC region)
  EXPECT_TRUE(r.Contains(0.5, -1.2));     // 1.44 m/s^2
  EXPECT_DOUBLE_EQ(r.BoundaryGap(6.0), 15.0);
  EXPECT_EQ(r.Describe(), "DRAC >= 1.2 m/s^2");
  // The edit resolves min_drac 0 to the learned strongest brake's magnitude.
  AidaLayout layout;
  layout.num_states = 3;
  layout.num_actions = 2;
  layout.horizon = 4;
  Eigen::VectorXd means(2);
  means << -1.5, 1.0;
  NearCrashEditOptions o;
  o.region.trigger = NearCrashTrigger::kRequiredDeceleration;
  const NearCrashEdit edit = EditForNearCrash(layout, Eigen::VectorXd::Zero(layout.num_parameters()), InputScaling{}, means, o);
  EXPECT_DOUBLE_EQ(edit.region.min_drac_mps2, 1.5);
  const Eigen::Matrix3Xd points = NearCrashObservations(edit.region, 30);
  ASSERT_GT(points.cols(), 10);
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    EXPECT_GE(points(1, k) * points(1, k) / (2 * points(0, k)), 1.5 - 1e-12);
  }
}

TEST(AidaEdit, TheRegionIsClosingWithinTheTimeToCollision) {
  NearCrashRegion r;
  EXPECT_TRUE(r.Contains(10.0, -6.0));    // TTC 1.7 s
  EXPECT_FALSE(r.Contains(10.0, -4.0));   // TTC 2.5 s
  EXPECT_FALSE(r.Contains(1.0, 0.0));     // close but not closing
  EXPECT_FALSE(r.Contains(1.0, -0.2));    // below min_closing
  const Eigen::Matrix3Xd points = NearCrashObservations(r, 30);
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    EXPECT_TRUE(r.Contains(points(0, k), points(1, k)));
    EXPECT_LT(points(2, k), 0.0);  // tau^-1 < 0 when closing
  }
}

}  // namespace
}  // namespace aida::models
