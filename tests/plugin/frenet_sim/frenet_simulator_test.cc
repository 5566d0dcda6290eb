#include "frenet_sim/frenet_simulator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "features/car_following_features.h"
#include "interaction/interaction_writer.h"
#include "interaction/lanelet_map.h"
#include "interaction/track_csv.h"
#include "models/idm.h"
#include "preprocess/preprocess.h"
#include "test_util/synthetic_road.h"

namespace aida::frenet_sim {
namespace {

// Plays back a fixed list of accelerations and records what it observes.
class ScriptedAgent final : public models::DriverAgent {
 public:
  explicit ScriptedAgent(std::vector<double> accel_mps2) : accel_(std::move(accel_mps2)) {}
  void Reset() override { next_ = 0; }
  void Observe(const features::CarFollowingObservation& o) override { observed.push_back(o); }
  const Eigen::VectorXd& ActionProbabilities() const override { return empty_; }
  double SampleAcceleration(std::mt19937_64&) override { return accel_[next_++]; }
  std::vector<features::CarFollowingObservation> observed;

 private:
  std::vector<double> accel_;
  std::size_t next_ = 0;
  Eigen::VectorXd empty_;
};

ReplayEpisode ConstantSpeedLead(int steps, double lead_s0_m, double lead_speed_mps, const FrenetState& ego0) {
  ReplayEpisode e;
  for (int t = 0; t < steps; ++t) {
    e.lead.push_back({lead_s0_m + lead_speed_mps * 0.1 * t, 0.0, lead_speed_mps, 0.0});
    e.ego.push_back(ego0);  // recorded ego: only its first state matters for these tests
  }
  return e;
}

TEST(StepEgo, IsTheConstantAccelerationUpdateAndNeverReverses) {
  const SimulatorOptions o;
  const FrenetState x{10.0, 0.5, 8.0, -0.1};
  const FrenetState n = StepEgo(x, 1.5, o);
  EXPECT_DOUBLE_EQ(n.s_m, 10.0 + 0.8 + 0.5 * 1.5 * 0.01);
  EXPECT_DOUBLE_EQ(n.s_dot_mps, 8.15);
  const double a_d = -0.01 * 0.5 - 0.2 * -0.1;  // lateral feedback
  EXPECT_DOUBLE_EQ(n.d_m, 0.5 - 0.01 + 0.5 * a_d * 0.01);
  EXPECT_DOUBLE_EQ(n.d_dot_mps, -0.1 + a_d * 0.1);
  const FrenetState stop = StepEgo({0.0, 0.0, 1.0, 0.0}, -20.0, o);
  EXPECT_EQ(stop.s_dot_mps, 0.0);
  EXPECT_DOUBLE_EQ(stop.s_m, 1.0 / 40.0);  // v^2 / (2 |a|)
}

TEST(Simulate, ReplayingTheRecordedAccelerationsGivesZeroDeviationAndTheRecordedFeatures) {
  // A recorded ego made by the same integrator from a smooth acceleration profile: replaying its
  // accelerations must reproduce it exactly, and the agent must observe the features of the recording.
  const int T = 200;
  std::vector<double> accel;
  ReplayEpisode e;
  e.ego_length_m = 4.5;
  e.lead_length_m = 5.0;
  e.lead_width_m = 2.0;
  FrenetState x{0.0, 0.3, 9.0, 0.0};
  for (int t = 0; t < T; ++t) {
    e.ego.push_back(x);
    e.lead.push_back({30.0 + 9.5 * 0.1 * t, 0.0, 9.5, 0.0});
    accel.push_back(0.8 * std::sin(0.05 * t));
    x = StepEgo(x, accel.back(), SimulatorOptions{});
  }
  ScriptedAgent agent(accel);
  std::mt19937_64 rng(1);
  const OnlineResult r = Simulate(agent, e, rng);
  EXPECT_EQ(r.end, EndReason::kCompleted);
  EXPECT_EQ(r.steps, T);
  EXPECT_EQ(r.ade_m, 0.0);
  ASSERT_EQ(agent.observed.size(), static_cast<std::size_t>(T - 1));
  for (int t = 0; t + 1 < T; ++t) {
    const auto expected = features::ObserveLead(e.ego[t].s_m, e.ego[t].s_dot_mps, e.ego_length_m, e.lead[t].s_m,
                                                e.lead[t].s_dot_mps, e.lead_length_m, e.lead_width_m);
    EXPECT_EQ(agent.observed[t].gap_m, expected.gap_m);
    EXPECT_EQ(agent.observed[t].tau_inv_per_s, expected.tau_inv_per_s);
  }
}

TEST(Simulate, AnIdmEgoBehindAConstantSpeedLeadSettlesAtTheIdmEquilibriumGap) {
  // a = 0 with dv = 0: d_eq = (d0 + v tau) / sqrt(1 - (v / v0)^4).
  const models::IdmParameters p{20.0, 1.2, 2.0, 1.0, 1.5};
  const double v = 10.0;
  const double d_eq = (p.min_gap_m + v * p.time_headway_s) / std::sqrt(1 - std::pow(v / p.desired_speed_mps, 4));
  ReplayEpisode e = ConstantSpeedLead(3000, 50.0, v, {0.0, 0.0, 8.0, 0.0});
  models::IdmAgent agent(p);
  std::mt19937_64 rng(1);
  const OnlineResult r = Simulate(agent, e, rng);
  ASSERT_EQ(r.end, EndReason::kCompleted);
  const FrenetState& last = r.ego.back();
  const double gap = features::BumperGap(e.lead.back().s_m, last.s_m, e.lead_length_m, e.ego_length_m);
  EXPECT_NEAR(gap, d_eq, 0.01);
  EXPECT_NEAR(last.s_dot_mps, v, 1e-3);
  EXPECT_FALSE(r.collision);
}

TEST(Simulate, AScriptedCollisionRunsToTheEndWithItsTimeSeverityAndOverlap) {
  // Ego at 10 m/s, lead stopped 20 m (bumper gap 16 m) ahead, the ego never brakes: the boxes first overlap
  // when the ego has covered 16 m, i.e. after 1.6 s (touching, not an overlap) + 1 step, at dv = -10 m/s. The
  // episode runs on: the ego passes through the lead (4 m boxes: overlap while -8 m < gap < 0, i.e. while the
  // ego has covered between 16 and 24 m) and on to the end, so ADE is over all 100 steps.
  ReplayEpisode e = ConstantSpeedLead(100, 20.0, 0.0, {0.0, 0.0, 10.0, 0.0});
  ScriptedAgent agent(std::vector<double>(100, 0.0));
  std::mt19937_64 rng(1);
  const OnlineResult r = Simulate(agent, e, rng);
  EXPECT_TRUE(r.collision);
  EXPECT_EQ(r.end, EndReason::kCompleted);
  EXPECT_EQ(r.steps, 100);
  EXPECT_EQ(r.deviation_m.size(), 100u);
  EXPECT_NEAR(r.first_collision_s, 1.7, 1e-9);
  EXPECT_DOUBLE_EQ(r.contact_rel_speed_mps, -10.0);
  EXPECT_EQ(r.num_contacts, 1);
  // Overlapping at covered 17, 18, ..., 23 m (t = 1.7 .. 2.3 s; at 24 m the boxes only touch): 7 steps.
  EXPECT_NEAR(r.overlap_s, 0.7, 1e-9);
  EXPECT_NEAR(r.min_gap_m, 16.0 - 99.0, 1e-9);  // 9.9 s at 10 m/s
}

TEST(Simulate, ADivergingEgoIsAveragedOverTheWholeEpisodeNotOnlyUntilContact) {
  // The recording's ego brakes to a stop behind the stopped lead; the simulated ego does not. ADE averages the
  // deviation over all steps, including those after the first contact.
  ReplayEpisode e = ConstantSpeedLead(60, 30.0, 0.0, {0.0, 0.0, 5.0, 0.0});
  for (int t = 1; t < 60; ++t) e.ego[t] = StepEgo(e.ego[t - 1], -2.0, SimulatorOptions{});
  ScriptedAgent agent(std::vector<double>(60, 1.0));
  std::mt19937_64 rng(1);
  const OnlineResult r = Simulate(agent, e, rng);
  ASSERT_TRUE(r.collision);
  EXPECT_EQ(r.steps, 60);
  double sum = 0;
  for (int t = 0; t < 60; ++t) sum += std::abs(r.ego[t].s_m - e.ego[t].s_m);
  EXPECT_NEAR(r.ade_m, sum / 60, 1e-9);
  EXPECT_GT(r.first_collision_s, 0.0);
  EXPECT_LT(r.contact_rel_speed_mps, 0.0);
}

TEST(Simulate, ANearMissInTheNextLaneIsNotACollision) {
  ReplayEpisode e = ConstantSpeedLead(100, 20.0, 0.0, {0.0, 0.0, 10.0, 0.0});
  for (auto& l : e.lead) l.d_m = 1.9;  // 1.9 m to the side: boxes 1.8 m wide pass 0.1 m apart
  ScriptedAgent agent(std::vector<double>(100, 0.0));
  std::mt19937_64 rng(1);
  const OnlineResult r = Simulate(agent, e, rng);
  EXPECT_FALSE(r.collision);
  EXPECT_EQ(r.end, EndReason::kCompleted);
  EXPECT_EQ(r.first_collision_s, -1);
}

TEST(Simulate, ANonFiniteActionEndsTheEpisodeWithoutNaNInTheResult) {
  ReplayEpisode e = ConstantSpeedLead(50, 40.0, 10.0, {0.0, 0.0, 10.0, 0.0});
  std::vector<double> accel(50, 0.1);
  accel[10] = std::numeric_limits<double>::quiet_NaN();
  ScriptedAgent agent(accel);
  std::mt19937_64 rng(1);
  const OnlineResult r = Simulate(agent, e, rng);
  EXPECT_EQ(r.end, EndReason::kNonFiniteState);
  EXPECT_EQ(r.steps, 11);
  EXPECT_TRUE(std::isfinite(r.ade_m));
  EXPECT_TRUE(std::isfinite(r.min_gap_m));
  for (const auto& x : r.ego) EXPECT_TRUE(std::isfinite(x.s_m));
}

TEST(ObserveAt, EqualsPreprocessingsFeaturesOnARecordedEpisode) {
  // A follower behind a lead with oscillating speed on a straight road, through the real preprocessing: the
  // simulator's observation of every recorded (ego, lead) state equals the dataset's feature columns.
  testing::TempDir dir;
  testing::WriteStraightRoad(dir / "road.osm", 1, 800.0, 2);
  const preprocess::LaneNetwork network(interaction::ReadLaneletMap(dir / "road.osm"));
  std::set<long> ids;
  for (const auto& l : network.map().lanelets) ids.insert(l.id);
  const auto lead_x = [](double t) { return 40.0 + 9.0 * t + 3.0 * std::sin(0.3 * t); };
  const std::vector<testing::ScriptedVehicle> vehicles = {
      {1, 1, 300, 4.6, 1.9, lead_x, testing::Constant(testing::LaneCentreY(0))},
      {2, 1, 300, 4.2, 1.8, [&](double t) { return lead_x(t - 1.2) - 18.0; }, testing::Constant(testing::LaneCentreY(0))}};
  const std::string csv = interaction::FormatTrackCsv(testing::RowsOf(vehicles), 6);
  preprocess::PreprocessOptions options;
  options.progress = false;
  const auto result = preprocess::Preprocess(network, preprocess::AllLaneletsDense("synthetic", ids),
                                             {{"synthetic/vehicle_tracks_000", interaction::ParseTrackCsv(csv, "synthetic.csv")}},
                                             options);
  ASSERT_FALSE(result.dataset.episodes.empty());
  int checked = 0;
  for (const auto& episode : result.dataset.episodes) {
    const ReplayEpisode replay = ReplayEpisodeOf(episode);
    for (int t = 0; t < episode.num_steps(); ++t) {
      const auto o = ObserveAt(replay.ego[t], replay.lead[t], replay);
      EXPECT_DOUBLE_EQ(o.gap_m, episode.steps(t, preprocess::kGap)) << t;
      EXPECT_DOUBLE_EQ(o.rel_speed_mps, episode.steps(t, preprocess::kRelSpeed)) << t;
      EXPECT_DOUBLE_EQ(o.tau_inv_per_s, episode.steps(t, preprocess::kTauInv)) << t;
      EXPECT_DOUBLE_EQ(o.speed_mps, episode.steps(t, preprocess::kSpeed)) << t;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

}  // namespace
}  // namespace aida::frenet_sim
