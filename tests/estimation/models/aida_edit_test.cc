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
  ASSERT_EQ(w.num_states, S + 1);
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
  const int S = layout_.num_states, off = edit_.action_offset, star = edit_.danger_state;
  const double eps = options_.entry_probability;
  for (int a = 0; a < layout_.num_actions; ++a) {
    const Eigen::MatrixXd& t = after_.transition[a + off];
    for (int s = 0; s < S; ++s) {
      EXPECT_NEAR(t(s, star), eps, 1e-12);
      // The learned rows are scaled by 1 - eps, nothing else.
      for (int to = 0; to < S; ++to) EXPECT_NEAR(t(s, to), (1 - eps) * before_.transition[a](s, to), 1e-12);
    }
    // Escape in proportion to the braking (learned action a has mean means_[a]).
    const double m_min = edit_.action_means_mps2.minCoeff();
    EXPECT_NEAR(1 - t(star, star), options_.max_escape * std::max(0.0, means_[a] / m_min), 1e-9);
  }
  if (off > 0) {
    EXPECT_DOUBLE_EQ(edit_.action_means_mps2[0], -options_.emergency_brake_mps2);
    for (int s = 0; s < S; ++s) EXPECT_NEAR(after_.transition[0](s, star), options_.misuse, 1e-12);
    EXPECT_NEAR(1 - after_.transition[0](star, star), options_.max_escape, 1e-12);
  }
  const double least_preferred = before_.log_preference.minCoeff();
  EXPECT_NEAR(after_.log_preference[star] - after_.log_preference.head(S).minCoeff(), -options_.preference_gap_nats, 1e-9);
  EXPECT_NEAR(after_.log_preference.head(S).minCoeff(), least_preferred, 1e-3);
  EXPECT_NEAR(after_.initial[star], eps, 1e-12);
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
    in_danger += a.belief[edit_.danger_state] > 0.5 ? 1 : 0;
  }
  EXPECT_GE(harder, 0.9 * static_cast<double>(grid.cols()));
  EXPECT_GE(in_danger, 0.9 * static_cast<double>(grid.cols()));
  // In s* itself the strongest brake is (nearly) certain.
  Eigen::VectorXd q = after_.q1().row(edit_.danger_state).transpose();
  q = (q.array() - q.maxCoeff()).exp().matrix();
  EXPECT_GT(q[0] / q.sum(), 0.95);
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

INSTANTIATE_TEST_SUITE_P(Layouts, AidaEditTest,
                         ::testing::Values(Case{CovarianceType::kFull, 0, 0.0}, Case{CovarianceType::kFull, 0, 4.5},
                                           Case{CovarianceType::kDiagonal, 0, 4.5}, Case{CovarianceType::kFull, 5, 4.5},
                                           Case{CovarianceType::kFull, 5, 4.5, NearCrashTrigger::kRequiredDeceleration},
                                           Case{CovarianceType::kDiagonal, 0, 4.5, NearCrashTrigger::kRequiredDeceleration}),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           const Case& c = param_info.param;
                           return std::string(c.covariance == CovarianceType::kFull ? "Full" : "Diagonal") + "Flow" +
                                  std::to_string(c.flow_hidden) + (c.emergency_brake_mps2 > 0 ? "Emergency" : "Learned") +
                                  (c.trigger == NearCrashTrigger::kTimeToCollision ? "Ttc" : "Drac");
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
