// AIDA training: parameter recovery on data simulated from a known small model, seeded determinism, and the
// closed-loop agent against the batched objective.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "models/aida_agent.h"
#include "models/aida_objective.h"
#include "test_util/probability_checks.h"
#include "training/aida_trainer.h"

namespace aida::training {
namespace {

using models::AidaLayout;
using models::AidaSequence;

// The true model: three well-separated states in a 3-D observation space; action 0 stays, action 1 moves to
// the next state, action 2 to the previous (each with probability 0.85); state 2 is preferred.
struct TrueModel {
  AidaLayout layout;
  Eigen::VectorXd theta;
  TrueModel() {
    layout.num_states = 3;
    layout.num_actions = 3;
    layout.obs_dim = 3;
    layout.horizon = 5;
    theta = Eigen::VectorXd::Zero(layout.num_parameters());
    for (int a = 0; a < 3; ++a) {
      Eigen::Map<Eigen::MatrixXd> logits(theta.data() + layout.transition_offset() + a * 9, 3, 3);
      for (int s = 0; s < 3; ++s) {
        const int to = a == 0 ? s : a == 1 ? (s + 1) % 3 : (s + 2) % 3;
        for (int n = 0; n < 3; ++n) logits(s, n) = std::log(n == to ? 0.85 : 0.075);
      }
    }
    theta.segment(layout.preference_offset(), 3) << 0.0, 0.5, 2.5;
    Eigen::Map<Eigen::MatrixXd>(theta.data() + layout.mean_offset(), 3, 3) << -2.5, 0.0, 2.5,  //
        0.0, 2.5, 0.0,                                                                        //
        0.5, -0.5, 0.0;
    for (int s = 0; s < 3; ++s) theta.segment(layout.cholesky_offset() + s * 6, 3).setConstant(std::log(0.5));
  }
};

// Episodes of the closed loop: hidden s_t, o_t ~ O(.|s_t), the agent's belief and a_t ~ pi(.|b_t),
// s_{t+1} ~ T[a_t](.|s_t).
std::vector<AidaSequence> Simulate(const TrueModel& m, int episodes, int steps, std::uint64_t seed) {
  auto plan = std::make_shared<models::AidaPlan>();
  models::ComputePlan(m.layout, m.theta.data(), *plan);
  models::AidaAgent agent(m.layout, plan, models::InputScaling{}, Eigen::VectorXd::LinSpaced(3, -1, 1));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<AidaSequence> out;
  for (int e = 0; e < episodes; ++e) {
    AidaSequence seq;
    seq.observations.resize(3, steps);
    agent.Reset();
    int s = static_cast<int>(rng() % 3);
    for (int t = 0; t < steps; ++t) {
      Eigen::VectorXd z(3);
      for (int i = 0; i < 3; ++i) z[i] = normal(rng);
      const Eigen::VectorXd o = plan->cholesky[s] * z + m.theta.segment(m.layout.mean_offset() + 3 * s, 3);
      seq.observations.col(t) = o;
      agent.Observe({o[0], o[1], o[2], 0.0});
      agent.SampleAcceleration(rng);
      const int a = agent.previous_action();
      seq.actions.push_back(a);
      s = models::SampleCategorical(plan->transition[a].row(s).transpose(), rng);
    }
    out.push_back(std::move(seq));
  }
  return out;
}

double PolicyLogLikelihoodPerStep(const AidaLayout& layout, const Eigen::VectorXd& theta, const std::vector<AidaSequence>& data) {
  std::vector<int> all(data.size());
  std::iota(all.begin(), all.end(), 0);
  models::AidaObjective objective(layout, {1.0});
  const auto v = objective.Evaluate(theta, models::MakeAidaBatch(data, all, layout.num_actions), nullptr);
  return v.policy_log_likelihood / static_cast<double>(v.num_steps);
}

TEST(TrainAida, RecoversASimulatedModelUpToStatePermutation) {
  const TrueModel truth;
  const auto train = Simulate(truth, 300, 60, 1), test = Simulate(truth, 100, 60, 2);
  AidaTrainOptions o = DefaultAidaTrainOptions();
  o.layout = truth.layout;
  o.train.epochs = 150;
  o.train.adam.learning_rate = 0.05;
  o.train.progress = false;
  o.train.seed = 3;
  const AidaTrainResult r = TrainAida(train, o);
  const Eigen::VectorXd& fit = r.train.parameters;

  // Held-out action log-likelihood within 0.02 nats per step of the true model's (the sampling error of
  // the 6,000 test steps' mean is about 0.01).
  const double true_ll = PolicyLogLikelihoodPerStep(truth.layout, truth.theta, test);
  const double fit_ll = PolicyLogLikelihoodPerStep(truth.layout, fit, test);
  EXPECT_GT(fit_ll, true_ll - 0.02) << "true " << true_ll << " fitted " << fit_ll;

  // Match fitted states to true ones by their means, then compare transitions and preferences.
  models::AidaPlan true_plan, fit_plan;
  models::ComputePlan(truth.layout, truth.theta.data(), true_plan);
  models::ComputePlan(truth.layout, fit.data(), fit_plan);
  const Eigen::Map<const Eigen::MatrixXd> true_means(truth.theta.data() + truth.layout.mean_offset(), 3, 3);
  const Eigen::Map<const Eigen::MatrixXd> fit_means(fit.data() + truth.layout.mean_offset(), 3, 3);
  std::vector<int> perm(3);  // perm[true state] = fitted state
  for (int s = 0; s < 3; ++s) (fit_means.colwise() - true_means.col(s)).colwise().norm().minCoeff(&perm[s]);
  std::vector<int> sorted = perm;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_EQ(sorted, (std::vector<int>{0, 1, 2})) << "states not matched one to one";
  for (int s = 0; s < 3; ++s) EXPECT_LT((fit_means.col(perm[s]) - true_means.col(s)).norm(), 0.1) << "state " << s;
  for (int a = 0; a < 3; ++a) {
    for (int s = 0; s < 3; ++s) {
      for (int n = 0; n < 3; ++n) {
        EXPECT_NEAR(fit_plan.transition[a](perm[s], perm[n]), true_plan.transition[a](s, n), 0.06) << a << ":" << s << "->" << n;
      }
    }
  }
  // The preferred state is recovered and the preference order is the true one.
  Eigen::Vector3d fit_pref;
  for (int s = 0; s < 3; ++s) fit_pref[s] = fit_plan.log_preference[perm[s]];
  EXPECT_GT(fit_pref[2], fit_pref[1]);
  EXPECT_GT(fit_pref[1], fit_pref[0]);
}

TEST(TrainAida, TheSameSeedGivesBitIdenticalParameters) {
  const TrueModel truth;
  const auto data = Simulate(truth, 40, 30, 5);
  AidaTrainOptions o = DefaultAidaTrainOptions();
  o.layout = truth.layout;
  o.train.epochs = 5;
  o.train.batch_episodes = 16;
  o.train.progress = false;
  o.train.seed = 9;
  const Eigen::VectorXd a = TrainAida(data, o).train.parameters, b = TrainAida(data, o).train.parameters;
  EXPECT_EQ(a, b);
  o.train.seed = 10;
  EXPECT_NE(a, TrainAida(data, o).train.parameters);
}

TEST(AidaAgent, BeliefsAndPoliciesEqualTheBatchedFilterOnARecordedEpisode) {
  const TrueModel truth;
  const auto data = Simulate(truth, 2, 25, 7);
  auto plan = std::make_shared<models::AidaPlan>();
  models::ComputePlan(truth.layout, truth.theta.data(), *plan);
  models::AidaAgent agent(truth.layout, plan, models::InputScaling{}, Eigen::VectorXd::LinSpaced(3, -1, 1));
  models::AidaObjective objective(truth.layout, {1.0});
  objective.Evaluate(truth.theta, models::MakeAidaBatch(data, {1}, truth.layout.num_actions), nullptr);
  agent.Reset();
  for (int t = 0; t < data[1].num_steps(); ++t) {
    const Eigen::VectorXd o = data[1].observations.col(t);
    agent.Observe({o[0], o[1], o[2], 0.0});
    EXPECT_TRUE(testing::IsProbabilityVector(agent.Belief(), 1e-12));
    EXPECT_LT((agent.Belief() - objective.beliefs().col(t)).cwiseAbs().maxCoeff(), 1e-12) << t;
    EXPECT_LT((agent.ActionProbabilities().array().log().matrix() - objective.log_policies().col(t)).cwiseAbs().maxCoeff(), 1e-10);
    agent.SetTakenAction(data[1].actions[t]);
  }
}

}  // namespace
}  // namespace aida::training
