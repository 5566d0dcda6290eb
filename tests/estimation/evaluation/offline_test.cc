#include "evaluation/offline.h"

#include <gtest/gtest.h>

#include <cmath>

namespace aida::evaluation {
namespace {

// A fixed categorical policy over two actions with means -1 and +1, recording the actions it is told.
class FixedPolicyAgent final : public models::DriverAgent {
 public:
  explicit FixedPolicyAgent(double p_up) : probabilities_(2) { probabilities_ << 1 - p_up, p_up; }
  void Reset() override { ++resets; }
  void Observe(const features::CarFollowingObservation& o) override { observed_gaps.push_back(o.gap_m); }
  const Eigen::VectorXd& ActionProbabilities() const override { return probabilities_; }
  double SampleAcceleration(std::mt19937_64& rng) override { return models::SampleCategorical(probabilities_, rng) == 1 ? 1.0 : -1.0; }
  void SetTakenAction(int action) override { taken.push_back(action); }
  int resets = 0;
  std::vector<double> observed_gaps;
  std::vector<int> taken;

 private:
  Eigen::VectorXd probabilities_;
};

training::TrainingEpisode ConstantEpisode(int steps, double accel) {
  training::TrainingEpisode e;
  e.dataset_episode = 7;
  e.features.resize(steps, training::kNumFeatures);
  e.accel_mps2 = Eigen::VectorXd::Constant(steps, accel);
  for (int t = 0; t < steps; ++t) {
    e.features.row(t) << 10.0 + t, 0.1, 0.01, 5.0;
    e.actions.push_back(t % 2);
  }
  return e;
}

TEST(EvaluateOfflineEpisode, MaeEqualsTheExpectedAbsoluteErrorOfThePolicy) {
  // u = 0.5, u_hat = +1 with probability 0.75 and -1 with 0.25: E|u_hat - u| = 0.75 * 0.5 + 0.25 * 1.5 = 0.75.
  // 2,000 steps x 30 samples: the standard error of the mean is 0.433 / sqrt(60,000) = 0.0018; tolerance 4 se.
  FixedPolicyAgent agent(0.75);
  std::mt19937_64 rng(1);
  const auto episode = ConstantEpisode(2000, 0.5);
  const OfflineEpisodeResult r = EvaluateOfflineEpisode(agent, episode, 30, rng);
  EXPECT_NEAR(r.mae_mps2, 0.75, 4 * 0.0018);
  EXPECT_EQ(r.dataset_episode, 7);
  // The prediction band: mean 0.5 and sd sqrt(1 - 0.25) = 0.866 of the two-point distribution, on average.
  double mean = 0, sd = 0;
  for (int t = 0; t < 2000; ++t) {
    mean += r.predicted_mean_mps2[t] / 2000;
    sd += r.predicted_sd_mps2[t] / 2000;
  }
  EXPECT_NEAR(mean, 0.5, 0.01);
  EXPECT_NEAR(sd, 0.866, 0.03);  // the per-step sample sd of 30 draws is biased low by about 1.7%
}

TEST(EvaluateOfflineEpisode, FeedsTheRecordedHistoryAndActions) {
  FixedPolicyAgent agent(0.5);
  std::mt19937_64 rng(2);
  const auto episode = ConstantEpisode(5, 0.0);
  EvaluateOfflineEpisode(agent, episode, 3, rng);
  EXPECT_EQ(agent.resets, 1);
  EXPECT_EQ(agent.observed_gaps, (std::vector<double>{10, 11, 12, 13, 14}));
  EXPECT_EQ(agent.taken, episode.actions);
}

TEST(EvaluateOfflineEpisode, IdmIsScoredByItsDeterministicRule) {
  const models::IdmParameters p{12.0, 1.0, 2.0, 1.0, 2.0};
  models::IdmAgent agent(p);
  std::mt19937_64 rng(3);
  const auto episode = ConstantEpisode(20, 0.2);
  const OfflineEpisodeResult r = EvaluateOfflineEpisode(agent, episode, 30, rng);
  double expected = 0;
  for (int t = 0; t < 20; ++t) expected += std::abs(models::IdmAcceleration(p, 5.0, 10.0 + t, 0.1) - 0.2) / 20;
  EXPECT_NEAR(r.mae_mps2, expected, 1e-12);
  EXPECT_EQ(r.predicted_sd_mps2[3], 0.0);
}

}  // namespace
}  // namespace aida::evaluation
