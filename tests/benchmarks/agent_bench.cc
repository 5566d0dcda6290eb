// Closed-loop cost of one agent step (Observe + action distribution + sample), one vehicle, one thread.
// Target (issue "Estimation II"): AIDA belief update + policy <= 2 us per vehicle-step at S = 20, A = 15.
//   BM_AgentStep/<model>  where model is idm, bc-mlp, bc-rnn, aida, aida-flow
// Run: build/tests/benchmarks/bench_agents (the Time column is the cost of one vehicle-step)
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "models/agent.h"
#include "models/aida_agent.h"
#include "frenet_sim/frenet_simulator.h"
#include "test_util/random_aida_plan.h"

namespace aida::models {
namespace {

std::vector<features::CarFollowingObservation> Observations() {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<features::CarFollowingObservation> out;
  for (int i = 0; i < 1024; ++i) out.push_back({5 + 40 * unit(rng), unit(rng) - 0.5, 0.1 * (unit(rng) - 0.5), 8 * unit(rng)});
  return out;
}

InputScaling Scaling() {
  InputScaling s;
  s.mean << 20, 0, 0;
  s.sd << 10, 0.5, 0.05;
  return s;
}

// `count` agents of one model sharing its parameters, as AgentFactory makes them.
std::vector<std::unique_ptr<DriverAgent>> MakeBenchAgents(int kind, int count) {
  const Eigen::VectorXd means = Eigen::VectorXd::LinSpaced(15, -3, 3);
  std::vector<std::unique_ptr<DriverAgent>> agents;
  if (kind == 0) {
    for (int i = 0; i < count; ++i) agents.push_back(std::make_unique<IdmAgent>(IdmParameters{14, 1.1, 2.0, 1.2, 1.8}));
  } else if (kind == 1) {
    const MlpLayout mlp({3, 40, 40, 40, 15});
    const SharedParameters theta = std::make_shared<const Eigen::VectorXd>(InitialiseMlp(mlp, 1));
    for (int i = 0; i < count; ++i) agents.push_back(std::make_unique<BcMlpAgent>(mlp, theta, Scaling(), means));
  } else if (kind == 2) {
    const BcRnnLayout rnn(3, 30, {30, 30, 30}, 15);
    Eigen::VectorXd theta(rnn.num_parameters());
    theta << InitialiseGru(rnn.gru, 1), InitialiseMlp(rnn.head, 2);
    const SharedParameters shared = std::make_shared<const Eigen::VectorXd>(std::move(theta));
    for (int i = 0; i < count; ++i) agents.push_back(std::make_unique<BcRnnAgent>(rnn, shared, Scaling(), means));
  } else {
    AidaLayout layout;
    layout.flow_hidden = kind == 4 ? 30 : 0;
    const auto plan = testing::RandomAidaPlan(layout);
    for (int i = 0; i < count; ++i) agents.push_back(std::make_unique<AidaAgent>(layout, plan, Scaling(), means));
  }
  return agents;
}

const char* const kNames[] = {"idm", "bc-mlp", "bc-rnn", "aida", "aida-flow"};

void BM_AgentStep(benchmark::State& state) {
  state.SetLabel(kNames[state.range(0)]);
  auto agent = std::move(MakeBenchAgents(static_cast<int>(state.range(0)), 1).front());
  const auto obs = Observations();
  std::mt19937_64 rng(3);
  std::size_t i = 0;
  double sink = 0;
  for (auto _ : state) {
    agent->Observe(obs[i++ & 1023]);
    sink += agent->SampleAcceleration(rng);
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK(BM_AgentStep)->DenseRange(0, 4);

// The same step for a fleet of 1000 agents of one model taken in turn, as the SUMO controller steps them;
// between fleet steps a 32 MiB sweep (untimed) evicts the caches, as SUMO's own step does, so each agent's
// state comes from memory when its turn comes. Second argument 1: the agents stepped together by the
// model's FleetObserver (one matrix-matrix product per layer) instead of one Observe each. Time per
// agent-step.
void BM_FleetStep(benchmark::State& state) {
  std::vector<double> sweep(4 << 20, 1.0);
  const bool together = state.range(1) == 1;
  state.SetLabel(std::string(kNames[state.range(0)]) + (together ? " fleet" : " one by one"));
  constexpr int kFleet = 1000;
  const auto fleet = MakeBenchAgents(static_cast<int>(state.range(0)), kFleet);
  const auto observer = fleet[0]->MakeFleetObserver();
  std::vector<DriverAgent*> members;
  for (const auto& a : fleet) members.push_back(a.get());
  const auto obs = Observations();
  std::mt19937_64 rng(3);
  double sink = 0;
  for (auto _ : state) {
    state.PauseTiming();
    for (double& x : sweep) x += 1.0;
    benchmark::DoNotOptimize(sweep.data());
    state.ResumeTiming();
    if (together) {
      observer->Observe(members.data(), obs.data(), kFleet);
    } else {
      for (int i = 0; i < kFleet; ++i) fleet[i]->Observe(obs[i]);
    }
    for (int i = 0; i < kFleet; ++i) sink += fleet[i]->SampleAcceleration(rng);
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * kFleet);
}
BENCHMARK(BM_FleetStep)->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}});

// Online evaluation throughput: whole 140-step Frenet-simulator episodes (observe, act, integrate, collision
// check). Targets (issue "Evaluation suite"): >= 1 M agent-steps/s for IDM, >= 200 k for AIDA, one core.
void BM_FrenetSimulate(benchmark::State& state) {
  state.SetLabel(kNames[state.range(0)]);
  auto agent = std::move(MakeBenchAgents(static_cast<int>(state.range(0)), 1).front());
  frenet_sim::ReplayEpisode e;
  for (int t = 0; t < 140; ++t) {
    e.lead.push_back({25.0 + 10.0 * 0.1 * t + std::sin(0.05 * t), 0.0, 10.0 + 0.5 * std::cos(0.05 * t), 0.0});
    e.ego.push_back({0.0, 0.1, 10.0, 0.0});
  }
  std::mt19937_64 rng(3);
  for (auto _ : state) benchmark::DoNotOptimize(frenet_sim::Simulate(*agent, e, rng).ade_m);
  state.counters["agent_steps_per_s"] = benchmark::Counter(139.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FrenetSimulate)->DenseRange(0, 4);

}  // namespace
}  // namespace aida::models

BENCHMARK_MAIN();
