#include "models/agent.h"
#include "models/aida_agent.h"
#include "test_util/random_aida_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

// Counts heap allocations so the tests can check that stepping an agent allocates nothing. The replaced
// global new/delete pair malloc with free consistently; GCC 12 cannot see that through inlined
// make_shared and warns.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace aida::models {
namespace {

std::vector<features::CarFollowingObservation> Observations(int n) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<features::CarFollowingObservation> out;
  for (int i = 0; i < n; ++i) out.push_back({5 + 40 * unit(rng), unit(rng) - 0.5, 0.1 * (unit(rng) - 0.5), 8 * unit(rng)});
  return out;
}

InputScaling Scaling() {
  InputScaling s;
  s.mean << 20, 0, 0;
  s.sd << 10, 0.5, 0.05;
  return s;
}

MatrixX<double> ScaledInputs(const std::vector<features::CarFollowingObservation>& obs) {
  MatrixX<double> x(obs.size(), 3);
  const InputScaling s = Scaling();
  for (std::size_t t = 0; t < obs.size(); ++t) {
    x.row(t) << (obs[t].gap_m - s.mean[0]) / s.sd[0], (obs[t].rel_speed_mps - s.mean[1]) / s.sd[1],
        (obs[t].tau_inv_per_s - s.mean[2]) / s.sd[2];
  }
  return x;
}

TEST(BcMlpAgent, StepProbabilitiesEqualTheBatchForwardPass) {
  const MlpLayout layout({3, 8, 8, 5});
  const Eigen::VectorXd theta = InitialiseMlp(layout, 3);
  BcMlpAgent agent(layout, theta, Scaling(), Eigen::VectorXd::LinSpaced(5, -2, 2));
  const auto obs = Observations(20);
  MatrixX<double> logits;
  MlpForward<double>(layout, theta.data(), ScaledInputs(obs), logits);
  for (std::size_t t = 0; t < obs.size(); ++t) {
    agent.Observe(obs[t]);
    const Eigen::RowVectorXd e = (logits.row(t).array() - logits.row(t).maxCoeff()).exp();
    EXPECT_LT((agent.ActionProbabilities().transpose() - e / e.sum()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(BcRnnAgent, StepProbabilitiesEqualTheSequenceForwardPassAndResetRestarts) {
  const BcRnnLayout layout(3, 6, {7}, 4);
  Eigen::VectorXd theta(layout.num_parameters());
  theta << InitialiseGru(layout.gru, 1), InitialiseMlp(layout.head, 2);
  theta.segment(layout.gru.h0(), 6).setConstant(0.3);
  BcRnnAgent agent(layout, theta, Scaling(), Eigen::VectorXd::LinSpaced(4, -1, 1));
  const auto obs = Observations(15);
  const MatrixX<double> expected = BcRnnActionProbabilities(layout, theta.data(), ScaledInputs(obs));
  for (int pass = 0; pass < 2; ++pass) {
    agent.Reset();
    for (std::size_t t = 0; t < obs.size(); ++t) {
      agent.Observe(obs[t]);
      EXPECT_LT((agent.ActionProbabilities().transpose() - expected.row(t)).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(IdmAgent, SamplesTheRule) {
  const IdmParameters p{14, 1.1, 2.0, 1.2, 1.8};
  IdmAgent agent(p);
  std::mt19937_64 rng(1);
  agent.Observe({20.0, -1.0, -0.05, 10.0});
  EXPECT_DOUBLE_EQ(agent.SampleAcceleration(rng), IdmAcceleration(p, 10.0, 20.0, -1.0));
  EXPECT_EQ(agent.ActionProbabilities().size(), 0);
}

TEST(SampleCategorical, FrequenciesMatchProbabilities) {
  Eigen::VectorXd p(4);
  p << 0.1, 0.2, 0.3, 0.4;
  std::mt19937_64 rng(2);
  std::vector<int> counts(4, 0);
  const int n = 40000;
  for (int i = 0; i < n; ++i) ++counts[SampleCategorical(p, rng)];
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(counts[k], n * p[k], 4 * std::sqrt(n * p[k] * (1 - p[k])));
}

TEST(DriverAgents, SteppingAllocatesNothing) {
  const MlpLayout mlp({3, 40, 40, 40, 15});
  const BcRnnLayout rnn(3, 30, {30, 30, 30}, 15);
  Eigen::VectorXd rnn_theta(rnn.num_parameters());
  rnn_theta << InitialiseGru(rnn.gru, 1), InitialiseMlp(rnn.head, 2);
  BcMlpAgent a(mlp, InitialiseMlp(mlp, 1), Scaling(), Eigen::VectorXd::LinSpaced(15, -3, 3));
  BcRnnAgent b(rnn, rnn_theta, Scaling(), Eigen::VectorXd::LinSpaced(15, -3, 3));
  IdmAgent c({14, 1.1, 2.0, 1.2, 1.8});
  AidaLayout aida_layout;
  aida_layout.flow_hidden = 30;  // the most expensive configuration: flow on
  AidaAgent d(aida_layout, testing::RandomAidaPlan(aida_layout), Scaling(), Eigen::VectorXd::LinSpaced(15, -3, 3));
  const auto obs = Observations(50);
  std::mt19937_64 rng(3);
  double sink = 0;
  const long before = g_allocations.load();
  for (DriverAgent* agent : std::initializer_list<DriverAgent*>{&a, &b, &c, &d}) {
    agent->Reset();
    for (const auto& o : obs) {
      agent->Observe(o);
      sink += agent->SampleAcceleration(rng);
    }
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

// A fleet of agents of one model stepped together gives each agent the probabilities (and, for the GRU,
// the hidden state that carries into later steps) of its own Observe. Fleet members join and leave between
// steps, so columns change owners; the fleet allocates only when it grows past its largest size.
template <typename MakeAgent>
void ExpectFleetMatchesSingleSteps(MakeAgent make) {
  constexpr int kAgents = 7, kSteps = 12;
  std::vector<std::unique_ptr<DriverAgent>> fleet, alone;
  for (int i = 0; i < kAgents; ++i) {
    fleet.push_back(make());
    alone.push_back(make());
  }
  const std::unique_ptr<FleetObserver> observer = fleet[0]->MakeFleetObserver();
  const auto obs = Observations(kAgents * kSteps);
  long allocations_after_growth = 0;
  for (int t = 0; t < kSteps; ++t) {
    // Step t drives agents (t % 3) .. kAgents-1, in reverse order at odd steps.
    std::vector<DriverAgent*> members;
    std::vector<features::CarFollowingObservation> member_obs;
    for (int i = t % 3; i < kAgents; ++i) {
      members.push_back(fleet[i].get());
      member_obs.push_back(obs[t * kAgents + i]);
      alone[i]->Observe(obs[t * kAgents + i]);
    }
    if (t % 2) {
      std::reverse(members.begin(), members.end());
      std::reverse(member_obs.begin(), member_obs.end());
    }
    const long before = g_allocations.load();
    observer->Observe(members.data(), member_obs.data(), members.size());
    if (t > 0) allocations_after_growth += g_allocations.load() - before;
    for (int i = t % 3; i < kAgents; ++i) {
      const Eigen::VectorXd &p = fleet[i]->ActionProbabilities(), &q = alone[i]->ActionProbabilities();
      ASSERT_EQ(p.size(), q.size());
      if (p.size() > 0) {
        ASSERT_LT((p - q).cwiseAbs().maxCoeff(), 1e-12) << "step " << t << " agent " << i;
      }
      std::mt19937_64 rng_p(t), rng_q(t);
      ASSERT_EQ(fleet[i]->SampleAcceleration(rng_p), alone[i]->SampleAcceleration(rng_q)) << "step " << t << " agent " << i;
    }
  }
  EXPECT_EQ(allocations_after_growth, 0);  // the largest fleet came first
}

TEST(FleetObserver, BcMlpFleetEqualsEachAgentsObserve) {
  const MlpLayout mlp({3, 9, 8, 5});
  const SharedParameters theta = std::make_shared<const Eigen::VectorXd>(InitialiseMlp(mlp, 1));
  ExpectFleetMatchesSingleSteps([&] { return std::make_unique<BcMlpAgent>(mlp, theta, Scaling(), Eigen::VectorXd::LinSpaced(5, -1, 1)); });
}

TEST(FleetObserver, BcRnnFleetEqualsEachAgentsObserveAcrossSteps) {
  const BcRnnLayout rnn(3, 6, {7}, 4);
  Eigen::VectorXd theta(rnn.num_parameters());
  theta << InitialiseGru(rnn.gru, 1), InitialiseMlp(rnn.head, 2);
  theta.segment(rnn.gru.h0(), 6).setConstant(0.3);
  const SharedParameters shared = std::make_shared<const Eigen::VectorXd>(theta);
  ExpectFleetMatchesSingleSteps([&] { return std::make_unique<BcRnnAgent>(rnn, shared, Scaling(), Eigen::VectorXd::LinSpaced(4, -1, 1)); });
}

// AIDA's belief carries across steps through the action taken; SampleAcceleration sets it in both copies.
// S = 20 runs the filter's fixed-size prediction kernel (small_product.h), S = 5 its general loop.
TEST(FleetObserver, AidaFleetEqualsEachAgentsObserveWithAndWithoutFlow) {
  for (int num_states : {5, 20}) {
    for (int flow_hidden : {0, 6}) {
      AidaLayout layout;
      layout.num_states = num_states;
      layout.num_actions = 4;
      layout.flow_hidden = flow_hidden;
      const std::shared_ptr<const AidaPlan> shared = testing::RandomAidaPlan(layout);
      ExpectFleetMatchesSingleSteps([&] { return std::make_unique<AidaAgent>(layout, shared, Scaling(), Eigen::VectorXd::LinSpaced(4, -1, 1)); });
    }
  }
}

TEST(FleetObserver, OtherModelsStepOneByOne) {
  ExpectFleetMatchesSingleSteps([] { return std::make_unique<IdmAgent>(IdmParameters{14, 1.1, 2.0, 1.2, 1.8}); });
}

TEST(FleetObserverDeathTest, AnAgentOfAnotherModelAborts) {
  const BcRnnLayout rnn(3, 6, {7}, 4);
  Eigen::VectorXd theta(rnn.num_parameters());
  theta << InitialiseGru(rnn.gru, 1), InitialiseMlp(rnn.head, 2);
  BcRnnAgent mine(rnn, theta, Scaling(), Eigen::VectorXd::LinSpaced(4, -1, 1));
  BcRnnAgent other(rnn, theta, Scaling(), Eigen::VectorXd::LinSpaced(4, -1, 1));  // same values, another model
  IdmAgent idm({14, 1.1, 2.0, 1.2, 1.8});
  const auto observer = mine.MakeFleetObserver();
  const features::CarFollowingObservation o{20, 0, 0, 10};
  for (DriverAgent* foreign : std::initializer_list<DriverAgent*>{&other, &idm}) {
    DriverAgent* members[] = {&mine, foreign};
    const features::CarFollowingObservation observations[] = {o, o};
    EXPECT_DEATH(observer->Observe(members, observations, 2), "another");
  }
}

}  // namespace
}  // namespace aida::models
