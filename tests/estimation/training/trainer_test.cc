#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "training/bc_mlp_trainer.h"
#include "training/training_data.h"
#include "model_io/model_file.h"
#include "test_util/synthetic_road.h"
#include "core/atomic_file.h"

namespace aida::training {
namespace {

// Episodes whose action is a deterministic function of the gap: a learnable BC problem.
std::vector<TrainingEpisode> SyntheticEpisodes(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<TrainingEpisode> out;
  for (int e = 0; e < count; ++e) {
    TrainingEpisode t;
    const int n = 20 + static_cast<int>(rng() % 30);
    t.features.resize(n, kNumFeatures);
    t.accel_mps2.resize(n);
    double gap = 5 + 40 * unit(rng);
    for (int s = 0; s < n; ++s) {
      gap = std::max(2.0, gap + 2 * (unit(rng) - 0.5));
      t.features.row(s) << gap, unit(rng) - 0.5, 0.01 * (unit(rng) - 0.5), 10.0;
      t.actions.push_back(gap < 15 ? 0 : gap < 30 ? 1 : 2);
      t.accel_mps2[s] = t.actions.back() - 1.0;
    }
    out.push_back(std::move(t));
  }
  return out;
}

Normalisation UnitNormalisation() {
  Normalisation n;
  n.mean << 25, 0, 0, 10;
  n.sd << 12, 0.3, 0.005, 1;
  return n;
}

// The training support is the q and 1 - q quantiles of the training steps per feature. Speeds are a shuffled
// 0, 1, ..., 999 over four episodes, so with q = 0.001 numpy's linear quantiles are 0.999 and 998.001 (h =
// 0.999 and 998.001), exactly one step lies below and one above; the support enters the id.
TEST(FitDiscretisation, RecordsTheTrainingStepsSupportPerFeature) {
  std::vector<double> speeds(1000);
  for (int i = 0; i < 1000; ++i) speeds[i] = i;
  std::mt19937_64 rng(3);
  std::shuffle(speeds.begin(), speeds.end(), rng);
  std::vector<preprocess::Episode> episodes(4);
  for (int e = 0; e < 4; ++e) {
    episodes[e].steps.setZero(250, preprocess::kNumColumns);
    for (int t = 0; t < 250; ++t) {
      auto row = episodes[e].steps.row(t);
      row[preprocess::kGap] = 10 + e;  // 10..13
      row[preprocess::kRelSpeed] = -1;
      row[preprocess::kSpeed] = speeds[250 * e + t];
      row[preprocess::kAccel] = (t % 2 ? 0.5 : -0.5) + 0.01 * e;
    }
  }
  std::vector<const preprocess::Episode*> pointers;
  for (const auto& e : episodes) pointers.push_back(&e);
  DiscretisationOptions o;
  o.fixed_k = 2;
  const Discretisation d = FitDiscretisation(pointers, o);
  ASSERT_TRUE(d.support.known());
  EXPECT_EQ(d.support.quantile, 0.001);
  EXPECT_NEAR(d.support.low[3], 0.999, 1e-9);
  EXPECT_NEAR(d.support.high[3], 998.001, 1e-9);
  EXPECT_EQ(d.support.low[0], 10.0);
  EXPECT_EQ(d.support.high[0], 13.0);
  EXPECT_EQ(d.support.low[1], -1.0);
  EXPECT_EQ(d.support.high[1], -1.0);
  Discretisation without = d;
  without.support = model_io::FeatureSupport();
  EXPECT_NE(model_io::DiscretisationId(without), d.id);
  EXPECT_EQ(model_io::DiscretisationId(d), d.id);
}

TEST(TrainBcMlp, LearnsALearnableProblemAndIsBitReproducible) {
  const auto data = SyntheticEpisodes(60, 1);
  const models::MlpLayout layout({3, 16, 16, 3});
  TrainOptions o;
  o.epochs = 60;
  o.batch_episodes = 10;
  o.adam.learning_rate = 0.01;
  o.progress = false;
  o.seed = 4;
  o.validation = {3, 17, 29, 41, 55};
  const TrainResult a = TrainBcMlp(layout, data, UnitNormalisation(), o);
  EXPECT_EQ(a.num_validation_episodes, 5);
  EXPECT_EQ(a.num_train_episodes, 55);
  const TrainResult b = TrainBcMlp(layout, data, UnitNormalisation(), o);
  EXPECT_EQ(a.parameters, b.parameters);  // bit-identical for the same seed
  EXPECT_EQ(a.validation_loss, b.validation_loss);
  EXPECT_LT(a.train_loss.back(), 0.3 * std::log(3.0));  // far below the uniform policy's NLL
  EXPECT_LT(a.validation_loss.back(), 0.4 * std::log(3.0));
  o.seed = 5;
  EXPECT_NE(TrainBcMlp(layout, data, UnitNormalisation(), o).parameters, a.parameters);
}

TEST(TrainBcRnn, LearnsAndIsBitReproducible) {
  const auto data = SyntheticEpisodes(40, 2);
  const models::BcRnnLayout layout(3, 8, {8}, 3);
  TrainOptions o;
  o.epochs = 40;
  o.batch_episodes = 10;
  o.adam.learning_rate = 0.01;
  o.progress = false;
  const TrainResult a = TrainBcRnn(layout, data, UnitNormalisation(), o);
  const TrainResult b = TrainBcRnn(layout, data, UnitNormalisation(), o);
  EXPECT_EQ(a.parameters, b.parameters);
  EXPECT_LT(a.train_loss.back(), 0.5 * std::log(3.0));
}

}  // namespace
}  // namespace aida::training

namespace aida::training {
namespace {

TEST(BcMlpLoss, Float32LossAndGradientMatchTheDoubleComputation) {
  // BC-MLP trains in float32; its loss and gradient must agree with the double-precision path (the one the
  // gradient checks verify) to float accuracy: relative 1e-5 on the loss, 1e-4 on each gradient entry.
  const auto data = SyntheticEpisodes(12, 4);
  const auto inputs = BcInputs(data, UnitNormalisation());
  const models::MlpLayout layout({3, 16, 16, 3});
  const Eigen::VectorXd theta = models::InitialiseMlp(layout, 6);
  std::vector<int> episodes(data.size());
  for (std::size_t i = 0; i < episodes.size(); ++i) episodes[i] = static_cast<int>(i);
  BcMlpWorkspace workspace;
  Eigen::VectorXd gradient;
  const double loss = BcMlpLoss(layout, theta, inputs, data, episodes, &gradient, workspace);

  models::MatrixX<double> x(0, 3), logits;
  std::vector<int> actions;
  for (int e : episodes) {
    x.conservativeResize(x.rows() + inputs[e].rows(), 3);
    x.bottomRows(inputs[e].rows()) = inputs[e];
    actions.insert(actions.end(), data[e].actions.begin(), data[e].actions.end());
  }
  const std::vector<double> weights(x.rows(), 1.0);
  std::vector<models::MatrixX<double>> activations;
  models::MlpForward<double>(layout, theta.data(), x, logits, &activations);
  models::MatrixX<double> logits_gradient;
  const double reference = models::SoftmaxNllWithGradient(logits, actions, weights, static_cast<double>(x.rows()), logits_gradient);
  Eigen::VectorXd reference_gradient = Eigen::VectorXd::Zero(theta.size());
  models::MlpBackward<double>(layout, theta.data(), activations, logits_gradient, reference_gradient.data());

  EXPECT_NEAR(loss, reference, 1e-5 * std::abs(reference));
  for (Eigen::Index k = 0; k < theta.size(); ++k) {
    EXPECT_NEAR(gradient[k], reference_gradient[k], 1e-4 * std::max(1.0, std::abs(reference_gradient[k]))) << k;
  }
}

}  // namespace
}  // namespace aida::training
