// Replayed leads in SUMO: the lead follows its recording, the ego is driven by the model, and the SUMO
// closed loop agrees with the Frenet simulator (an independent integrator) on the same episodes.
#include "sumo/sumo_replay.h"

#include <gtest/gtest.h>

#include <cmath>

#include "frenet_sim/frenet_simulator.h"
#include "model_io/agent_factory.h"
#include "test_util/model_files.h"
#include "test_util/synthetic_road.h"

namespace aida::sumo {
namespace {

// Lead with oscillating speed; the recorded ego follows it `lag_s` behind on the same path.
frenet_sim::ReplayEpisode FollowingEpisode(int id, double speed_mps, double amplitude_mps, double gap_m, int steps) {
  frenet_sim::ReplayEpisode e;
  e.dataset_episode = id;
  e.ego_length_m = 4.5;
  e.lead_length_m = 5.0;
  const double lag_s = 1.5;
  const auto lead_s = [&](double t) { return 100.0 + gap_m + speed_mps * t + amplitude_mps / 0.25 * std::sin(0.25 * t); };
  const auto lead_v = [&](double t) { return speed_mps + amplitude_mps * std::cos(0.25 * t); };
  for (int k = 0; k < steps; ++k) {
    const double t = 0.1 * k;
    e.lead.push_back({lead_s(t), 0.0, lead_v(t), 0.0});
    e.ego.push_back({lead_s(t - lag_s) - gap_m, 0.0, lead_v(t - lag_s), 0.0});
  }
  return e;
}

TEST(SumoReplay, LeadFollowsItsRecordingAndTheEgoDrivesLikeInTheFrenetSimulator) {
  testing::TempDir dir;
  testing::WriteIdmModel(dir / "idm.json", {20.0, 1.2, 2.0, 1.0, 1.5});
  const std::vector<frenet_sim::ReplayEpisode> episodes = {FollowingEpisode(7, 10.0, 2.0, 25.0, 400),
                                                           FollowingEpisode(9, 14.0, 1.0, 35.0, 250)};
  const std::vector<SumoReplayResult> r = ReplayInSumo(episodes, (dir / "idm.json").string(), {dir / "sumo", 0, 0});
  ASSERT_EQ(r.size(), 2u);
  const auto idm = model_io::MakeAgent(model_io::ReadModelFile(dir / "idm.json"), "idm.json");
  for (std::size_t k = 0; k < r.size(); ++k) {
    EXPECT_EQ(r[k].dataset_episode, episodes[k].dataset_episode);
    EXPECT_EQ(r[k].steps, episodes[k].num_steps());
    EXPECT_FALSE(r[k].collision);
    EXPECT_LT(r[k].lead_max_error_m, 0.01);  // the replay itself: within 1 cm of the recording
    EXPECT_EQ(r[k].deviation_m.front(), r[k].deviation_m.front());
    EXPECT_LT(r[k].deviation_m.front(), 1e-3);  // starts at the recorded state
    std::mt19937_64 rng(0);
    const frenet_sim::OnlineResult frenet = frenet_sim::Simulate(*idm, episodes[k], rng);
    // Semi-implicit Euler (SUMO) and exact constant acceleration (Frenet) differ by O(a dt) per step.
    EXPECT_NEAR(r[k].ade_m, frenet.ade_m, 0.05 + 0.05 * frenet.ade_m) << "episode " << k;
    EXPECT_GT(r[k].ade_m, 0.1);  // the model really drives: it does not just replay the ego
    std::printf("episode %d: lead error %.2g m, ADE SUMO %.3f m, Frenet %.3f m\n", r[k].dataset_episode, r[k].lead_max_error_m, r[k].ade_m,
                frenet.ade_m);
  }
  // Deterministic: the same inputs give the same outputs.
  const std::vector<SumoReplayResult> again = ReplayInSumo(episodes, (dir / "idm.json").string(), {dir / "sumo2", 0, 0});
  EXPECT_EQ(again[0].deviation_m, r[0].deviation_m);
}

}  // namespace
}  // namespace aida::sumo
