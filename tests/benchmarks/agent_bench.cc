// Closed-loop cost of one agent step (Observe + action distribution + sample), one vehicle, one thread.
// Target (issue "Estimation II"): AIDA belief update + policy <= 2 us per vehicle-step at S = 20, A = 15.
//   BM_AgentStep/<model>  where model is idm, bc-mlp, bc-rnn, aida, aida-flow
// Run: build/tests/benchmarks/bench_agents (the Time column is the cost of one vehicle-step)
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>

#include "models/agent.h"
#include "models/aida_agent.h"
#include "frenet_sim/frenet_simulator.h"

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

std::unique_ptr<DriverAgent> MakeBenchAgent(int kind) {
  const Eigen::VectorXd means = Eigen::VectorXd::LinSpaced(15, -3, 3);
  if (kind == 0) return std::make_unique<IdmAgent>(IdmParameters{14, 1.1, 2.0, 1.2, 1.8});
  if (kind == 1) {
    const MlpLayout mlp({3, 40, 40, 40, 15});
    return std::make_unique<BcMlpAgent>(mlp, InitialiseMlp(mlp, 1), Scaling(), means);
  }
  if (kind == 2) {
    const BcRnnLayout rnn(3, 30, {30, 30, 30}, 15);
    Eigen::VectorXd theta(rnn.num_parameters());
    theta << InitialiseGru(rnn.gru, 1), InitialiseMlp(rnn.head, 2);
    return std::make_unique<BcRnnAgent>(rnn, theta, Scaling(), means);
  }
  AidaLayout layout;
  layout.flow_hidden = kind == 4 ? 30 : 0;
  std::mt19937_64 rng(4);
  std::normal_distribution<double> normal(0.0, 0.3);
  Eigen::VectorXd theta(layout.num_parameters());
  for (Eigen::Index k = 0; k < theta.size(); ++k) theta[k] = normal(rng);
  auto plan = std::make_shared<AidaPlan>();
  ComputePlan(layout, theta.data(), *plan);
  return std::make_unique<AidaAgent>(layout, plan, Scaling(), means);
}

void BM_AgentStep(benchmark::State& state) {
  static const char* names[] = {"idm", "bc-mlp", "bc-rnn", "aida", "aida-flow"};
  state.SetLabel(names[state.range(0)]);
  auto agent = MakeBenchAgent(static_cast<int>(state.range(0)));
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

// Online evaluation throughput: whole 140-step Frenet-simulator episodes (observe, act, integrate, collision
// check). Targets (issue "Evaluation suite"): >= 1 M agent-steps/s for IDM, >= 200 k for AIDA, one core.
void BM_FrenetSimulate(benchmark::State& state) {
  static const char* names[] = {"idm", "bc-mlp", "bc-rnn", "aida", "aida-flow"};
  state.SetLabel(names[state.range(0)]);
  auto agent = MakeBenchAgent(static_cast<int>(state.range(0)));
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
