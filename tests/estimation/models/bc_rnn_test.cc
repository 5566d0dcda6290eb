#include "models/bc_rnn.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <random>

namespace aida::models {
namespace {

// A padded batch of three sequences of lengths 5, 3 and 4 with random inputs and actions.
SequenceBatch RandomBatch(int num_actions) {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> normal;
  const int lengths[3] = {5, 3, 4};
  SequenceBatch batch;
  for (int t = 0; t < 5; ++t) {
    MatrixX<double> x(3, 3);
    Eigen::VectorXd mask(3);
    std::vector<int> actions(3);
    for (int b = 0; b < 3; ++b) {
      for (int k = 0; k < 3; ++k) x(b, k) = normal(rng);
      mask[b] = t < lengths[b] ? 1.0 : 0.0;
      actions[b] = static_cast<int>(rng() % num_actions);
      batch.live_steps += mask[b];
    }
    batch.inputs.push_back(x);
    batch.masks.push_back(mask);
    batch.actions.push_back(actions);
  }
  return batch;
}

struct RnnProblem {
  BcRnnLayout layout{3, 4, {5, 5}, 6};
  SequenceBatch batch = RandomBatch(6);
  Eigen::VectorXd theta;
  RnnProblem() {
    std::mt19937_64 rng(2);
    std::normal_distribution<double> normal;
    theta.resize(layout.num_parameters());
    for (Eigen::Index k = 0; k < theta.size(); ++k) theta[k] = 0.5 * normal(rng);  // h0 non-zero too
  }
  Eigen::VectorXd Gradient() const {
    Eigen::VectorXd g(theta.size());
    BcRnnLossAndGradient(layout, theta.data(), batch, g.data());
    return g;
  }
};

TEST(BcRnn, LossOfTheBackwardPassEqualsTheTemplatedForward) {
  const RnnProblem p;
  Eigen::VectorXd g(p.theta.size());
  EXPECT_NEAR(BcRnnLossAndGradient(p.layout, p.theta.data(), p.batch, g.data()), BcRnnLoss<double>(p.layout, p.theta.data(), p.batch), 1e-12);
}

TEST(BcRnn, FloatTrainingPassAgreesWithDouble) {
  // Training runs the passes in float; against the double path (the one checked against the oracles) the
  // loss and gradient agree to float's precision.
  const RnnProblem p;
  const Eigen::VectorXd exact = p.Gradient();
  Eigen::VectorXd fast(p.theta.size());
  const double loss_fast = BcRnnLossAndGradient(p.layout, p.theta.data(), p.batch, fast.data(), Precision::kFloat);
  EXPECT_NEAR(loss_fast, BcRnnLoss<double>(p.layout, p.theta.data(), p.batch), 1e-5);
  EXPECT_LT((fast - exact).lpNorm<Eigen::Infinity>(), 1e-4 * std::max(1.0, exact.lpNorm<Eigen::Infinity>()));
  EXPECT_GT((fast - exact).lpNorm<Eigen::Infinity>(), 0.0);  // float really ran
}

TEST(BcRnn, GradientMatchesCentralDifferences) {
  const RnnProblem p;
  const Eigen::VectorXd g = p.Gradient();
  const double h = 1e-5;
  for (Eigen::Index k = 0; k < p.theta.size(); ++k) {
    Eigen::VectorXd a = p.theta, b = p.theta;
    a[k] += h;
    b[k] -= h;
    const double fd = (BcRnnLoss<double>(p.layout, a.data(), p.batch) - BcRnnLoss<double>(p.layout, b.data(), p.batch)) / (2 * h);
    EXPECT_NEAR(g[k], fd, 1e-6) << "parameter " << k;
  }
}

double DirectionalJet(const RnnProblem& p, const Eigen::VectorXd& u) {
  using Jet = ceres::Jet<double, 1>;
  std::vector<Jet> t(p.theta.size());
  for (Eigen::Index k = 0; k < p.theta.size(); ++k) {
    t[k] = Jet(p.theta[k]);
    t[k].v[0] = u[k];
  }
  return BcRnnLoss<Jet>(p.layout, t.data(), p.batch).v[0];
}

TEST(BcRnn, GradientMatchesDirectionalJetPass) {
  const RnnProblem p;
  std::mt19937_64 rng(4);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd u(p.theta.size());
    for (Eigen::Index k = 0; k < u.size(); ++k) u[k] = normal(rng);
    EXPECT_NEAR(p.Gradient().dot(u), DirectionalJet(p, u), 1e-10);
  }
}

TEST(BcRnn, TheJetCheckCatchesAWrongGradient) {
  // Forgetting the gradient into h0 (a typical BPTT bug) must be visible to the directional check.
  const RnnProblem p;
  Eigen::VectorXd wrong = p.Gradient();
  wrong.segment(p.layout.gru.h0(), p.layout.gru.hidden_size()).setZero();
  const Eigen::VectorXd u = Eigen::VectorXd::Ones(p.theta.size());
  EXPECT_GT(std::abs(wrong.dot(u) - DirectionalJet(p, u)), 1e-4);
}

TEST(BcRnn, MaskedStepsDoNotChangeTheLoss) {
  // Changing inputs of padded steps (mask 0) leaves the loss unchanged.
  RnnProblem p;
  const double before = BcRnnLoss<double>(p.layout, p.theta.data(), p.batch);
  p.batch.inputs[4](1, 0) += 10.0;  // sequence 1 has 3 steps
  EXPECT_DOUBLE_EQ(BcRnnLoss<double>(p.layout, p.theta.data(), p.batch), before);
}

TEST(BcRnnLayout, ParameterCountOfThePaperArchitecture) {
  // GRU 3 -> 30 (3*(3*30 + 30*30) + 2*90 + h0 30 = 3180) + head 30 -> 30 -> 30 -> 30 -> 15 (3*930 + 465).
  EXPECT_EQ(BcRnnLayout(3, 30, {30, 30, 30}, 15).num_parameters(), 3180 + 2790 + 465);
}

}  // namespace
}  // namespace aida::models

namespace aida::models {
namespace {

// The same three episodes as RandomBatch, longest first, with only the running ones in each step.
SequenceBatch PrefixBatch(const SequenceBatch& padded) {
  const int order[3] = {0, 2, 1};  // lengths 5, 4, 3
  const int lengths[3] = {5, 3, 4};
  SequenceBatch batch;
  for (int t = 0; t < padded.num_steps(); ++t) {
    int live = 0;
    for (int b : order) live += t < lengths[b];
    MatrixX<double> x(live, 3);
    std::vector<int> actions(live);
    for (int r = 0; r < live; ++r) {
      x.row(r) = padded.inputs[t].row(order[r]);
      actions[r] = padded.actions[t][order[r]];
    }
    batch.inputs.push_back(x);
    batch.masks.push_back(Eigen::VectorXd::Ones(live));
    batch.actions.push_back(actions);
    batch.live_steps += live;
  }
  return batch;
}

TEST(BcRnn, ShrinkingBatchEqualsThePaddedOne) {
  const RnnProblem p;
  const SequenceBatch prefix = PrefixBatch(p.batch);
  Eigen::VectorXd g_padded(p.theta.size()), g_prefix(p.theta.size());
  const double padded = BcRnnLossAndGradient(p.layout, p.theta.data(), p.batch, g_padded.data());
  EXPECT_NEAR(BcRnnLossAndGradient(p.layout, p.theta.data(), prefix, g_prefix.data()), padded, 1e-12);
  EXPECT_NEAR(BcRnnLoss<double>(p.layout, p.theta.data(), prefix), padded, 1e-12);
  EXPECT_LT((g_prefix - g_padded).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace aida::models
