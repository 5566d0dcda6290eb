// Training speed at the paper's data size (issue "Estimation I"): 615 training episodes of 140 steps,
// mini-batches of 100 episodes, K = 15 actions, one thread.
//   BM_BcMlpEpoch  epochs of BC-MLP 3-40-40-40-15 (target: 500 epochs <= 45 s, i.e. <= 90 ms/epoch)
//   BM_BcRnnEpoch  epochs of BC-RNN GRU(30) + 30-30-30-30-15 (target: 500 epochs <= 90 s, <= 180 ms/epoch)
//   BM_IdmFit      the Ceres maximum-likelihood IDM fit on the same 86,100 steps (target <= 1 s)
// Run: build/tests/benchmarks/bench_training
#include <benchmark/benchmark.h>

#include <random>

#include <Eigen/Core>

#include "models/idm.h"
#include "training/bc_mlp_trainer.h"
#include "training/idm_fit.h"
#include "training/aida_trainer.h"
#include "core/allocator_tuning.h"

namespace aida::training {
namespace {

constexpr int kEpisodes = 615, kSteps = 140, kActions = 15;

std::vector<TrainingEpisode> PaperSizeData() {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  const models::IdmParameters idm{12.2, 0.83, 1.07, 0.8, 2.68};
  std::vector<TrainingEpisode> out;
  for (int e = 0; e < kEpisodes; ++e) {
    TrainingEpisode t;
    t.features.resize(kSteps, kNumFeatures);
    t.accel_mps2.resize(kSteps);
    double gap = 10 + 20 * std::abs(normal(rng)), v = 5 + 3 * std::abs(normal(rng)), dv = 0;
    for (int s = 0; s < kSteps; ++s) {
      dv = 0.9 * dv + 0.3 * normal(rng);
      gap = std::max(1.0, gap + 0.1 * dv);
      const double a = models::IdmAcceleration(idm, v, gap, dv) + 0.4 * normal(rng);
      v = std::max(0.0, v + 0.1 * a);
      t.features.row(s) << gap, dv, dv / gap, v;
      t.accel_mps2[s] = a;
      t.actions.push_back(std::clamp(static_cast<int>((a + 3.0) / 6.0 * kActions), 0, kActions - 1));
    }
    out.push_back(std::move(t));
  }
  return out;
}

Normalisation Norm() {
  Normalisation n;
  n.mean << 20, 0, 0, 6;
  n.sd << 10, 1, 0.1, 3;
  return n;
}

// 25 epochs per measurement, so the allocator's warm-up (first-touch page faults) is amortised as
// in a real 500-epoch run; counters report seconds per epoch and the extrapolated 500 epochs.
constexpr int kEpochsPerRun = 25;

TrainOptions SomeEpochs() {
  TrainOptions o;
  o.epochs = kEpochsPerRun;
  o.batch_episodes = 100;
  o.progress = false;
  return o;
}

void BM_BcMlpEpoch(benchmark::State& state) {
  const auto data = PaperSizeData();
  const models::MlpLayout layout({3, 40, 40, 40, kActions});
  for (auto _ : state) benchmark::DoNotOptimize(TrainBcMlp(layout, data, Norm(), SomeEpochs()).parameters.data());
  state.counters["s_per_epoch"] = benchmark::Counter(kEpochsPerRun * state.iterations(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["s_per_500_epochs"] = benchmark::Counter(kEpochsPerRun * state.iterations() / 500.0, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BcMlpEpoch)->Unit(benchmark::kMillisecond);

void BM_BcRnnEpoch(benchmark::State& state) {
  const auto data = PaperSizeData();
  const models::BcRnnLayout layout(3, 30, {30, 30, 30}, kActions);
  for (auto _ : state) benchmark::DoNotOptimize(TrainBcRnn(layout, data, Norm(), SomeEpochs()).parameters.data());
  state.counters["s_per_epoch"] = benchmark::Counter(kEpochsPerRun * state.iterations(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["s_per_500_epochs"] = benchmark::Counter(kEpochsPerRun * state.iterations() / 500.0, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BcRnnEpoch)->Unit(benchmark::kMillisecond);

// AIDA at the paper's size: S = 20, A = 15, H = 30, full covariance; range(0) = flow hidden units (0: off).
// Timed is the training loop itself (TrainResult::wall_s: the epochs and their optimiser steps), not the
// once-per-run initialisation (k-means on 20k observations) and final evaluation on all episodes, whose
// first-touch page faults a short run would otherwise count many times too often.
// range(1) = k of the optional k-step prediction term (0: off, as in the paper).
// Targets (issue 14, one core): 500 epochs <= 30 s with the paper's flow.
void BM_AidaEpoch(benchmark::State& state) {
  const auto data = PaperSizeData();
  AidaTrainOptions o = DefaultAidaTrainOptions();
  o.layout.num_actions = kActions;
  o.layout.flow_hidden = static_cast<int>(state.range(0));
  const int k = static_cast<int>(state.range(1));  // the k-step prediction term (0: off, the default)
  if (k > 0) o.weights = {kDefaultLambda, k, 0.2};
  o.train = SomeEpochs();
  o.train.adam.learning_rate = 0.01;
  const auto sequences = AidaSequences(data, Norm());
  for (auto _ : state) {
    const AidaTrainResult r = TrainAida(sequences, o);
    benchmark::DoNotOptimize(r.train.parameters.data());
    state.SetIterationTime(r.train.wall_s);
  }
  // Floating-point work per step of the filter, policy and their adjoints (exp counted as one):
  // predictions and their adjoints 6 S^2, policy products 6 S A, quadratic log-likelihoods and adjoint 4 S F,
  // element-wise ~10 S + 5 A; the flow adds its MLP forward and backward, ~6 (3h + h^2 + 6h) per step; the
  // k-step prediction 8 k S^2 (its chain forward, again in the backward pass, the transition adjoint and pbar).
  // Rates are per manually timed second (the training loop).
  const double S = o.layout.num_states, A = o.layout.num_actions, F = 10, h = o.layout.flow_hidden;
  const double flops_per_epoch = kEpisodes * kSteps * (6 * S * S + 6 * S * A + 4 * S * F + 10 * S + 5 * A +
                                                       (h > 0 ? 6 * (3 * h + h * h + 6 * h) : 0.0) + 8 * k * S * S);
  state.counters["GFLOP_per_s"] = benchmark::Counter(flops_per_epoch * kEpochsPerRun * state.iterations() * 1e-9, benchmark::Counter::kIsRate);
  state.counters["s_per_epoch"] = benchmark::Counter(kEpochsPerRun * state.iterations(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["s_per_500_epochs"] = benchmark::Counter(kEpochsPerRun * state.iterations() / 500.0, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_AidaEpoch)->Args({0, 0})->Args({30, 0})->Args({30, 5})->UseManualTime()->Unit(benchmark::kMillisecond);

// The machine's practical double-precision peak on this build: a large Eigen GEMM (2 n^3 flops).
void BM_PeakGemm(benchmark::State& state) {
  const Eigen::Index n = 512;
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n), b = Eigen::MatrixXd::Random(n, n);
  Eigen::MatrixXd c(n, n);
  for (auto _ : state) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOP_per_s"] = benchmark::Counter(2.0 * n * n * n * state.iterations() * 1e-9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PeakGemm)->Unit(benchmark::kMillisecond);

void BM_IdmFit(benchmark::State& state) {
  std::vector<IdmSample> samples;
  for (const auto& e : PaperSizeData()) {
    for (int s = 0; s < e.num_steps(); ++s) samples.push_back({e.features(s, 3), e.features(s, 0), e.features(s, 1), e.accel_mps2[s]});
  }
  for (auto _ : state) benchmark::DoNotOptimize(FitIdm(samples).noise_sd_mps2);
}
BENCHMARK(BM_IdmFit)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aida::training

int main(int argc, char** argv) {
  aida::TuneAllocatorForLargeTemporaries();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
