#include "training/training_data.h"

#include "preprocess/vehicle_split.h"
#include "core/random.h"

#include <algorithm>
#include <numeric>
#include <random>

#include "core/error.h"
#include "core/hash.h"
#include "evaluation/statistics.h"

namespace aida::training {
namespace {

constexpr int kDatasetColumns[kNumFeatures] = {preprocess::kGap, preprocess::kRelSpeed, preprocess::kTauInv,
                                               preprocess::kSpeed};

}  // namespace

std::vector<const preprocess::Episode*> TrainEpisodes(const preprocess::Dataset& dataset, const std::string& group) {
  std::string g = group;
  if (g.empty()) g = dataset.metadata.value("config", nlohmann::json::object()).value("split_group", std::string("dense"));
  std::vector<const preprocess::Episode*> out;
  for (const auto& e : dataset.episodes) {
    if (e.group == g && e.split == preprocess::Split::kTrain) out.push_back(&e);
  }
  return out;
}

Discretisation FitDiscretisation(const std::vector<const preprocess::Episode*>& episodes, const DiscretisationOptions& o) {
  std::vector<double> accel;
  std::vector<double> values[kNumFeatures];
  Eigen::Matrix<double, 1, kNumFeatures> sum = Eigen::Matrix<double, 1, kNumFeatures>::Zero(), sum_sq = sum;
  long n = 0;
  for (const auto* e : episodes) {
    for (int t = 0; t < e->num_steps(); ++t) {
      accel.push_back(e->steps(t, preprocess::kAccel));
      for (int k = 0; k < kNumFeatures; ++k) {
        const double x = e->steps(t, kDatasetColumns[k]);
        sum[k] += x;
        sum_sq[k] += x * x;
        values[k].push_back(x);
      }
      ++n;
    }
  }
  if (n < 2 * o.k_max && o.fixed_k == 0) throw InputError({"dataset", 0, "episodes"}, "too few training steps for the BIC search");
  Discretisation d;
  d.normalisation.mean = sum / n;
  d.normalisation.sd = (sum_sq / n - d.normalisation.mean.cwiseProduct(d.normalisation.mean)).cwiseMax(1e-12).cwiseSqrt();
  d.support.quantile = o.support_quantile;
  for (int f = 0; f < kNumFeatures; ++f) {
    d.support.low[f] = evaluation::Quantile(values[f], o.support_quantile);
    d.support.high[f] = evaluation::Quantile(values[f], 1 - o.support_quantile);
  }
  int k = o.fixed_k;
  if (k <= 0) {
    std::vector<double> sample = accel;
    if (static_cast<int>(sample.size()) > o.bic_subsample) {
      std::vector<int> idx(sample.size());
      std::iota(idx.begin(), idx.end(), 0);
      std::mt19937_64 rng(o.seed);
      SeededShuffle(idx, rng);
      sample.clear();
      for (int i = 0; i < o.bic_subsample; ++i) sample.push_back(accel[idx[i]]);
    }
    const models::BicSelection s = models::SelectByBic(sample, o.k_min, o.k_max, o.seed);
    k = s.candidates[s.best_index];
    d.bic_curve = {{"k", s.candidates}, {"bic", s.bic}, {"best_k", k}, {"subsample", sample.size()}};
  }
  d.mixture = models::FitGaussianMixture(accel, k, o.seed).mixture;
  d.label_rule = o.label_rule;
  d.id = model_io::DiscretisationId(d);
  return d;
}

std::vector<TrainingEpisode> MakeTrainingEpisodes(const std::vector<const preprocess::Episode*>& episodes,
                                                  const Discretisation& discretisation) {
  std::vector<TrainingEpisode> out;
  for (const auto* e : episodes) {
    TrainingEpisode t;
    t.dataset_episode = e->id;
    t.features.resize(e->num_steps(), kNumFeatures);
    t.accel_mps2.resize(e->num_steps());
    for (int s = 0; s < e->num_steps(); ++s) {
      for (int k = 0; k < kNumFeatures; ++k) t.features(s, k) = e->steps(s, kDatasetColumns[k]);
      t.accel_mps2[s] = e->steps(s, preprocess::kAccel);
      t.actions.push_back(discretisation.Label(t.accel_mps2[s]));
    }
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<int> ValidationEpisodes(const std::vector<const preprocess::Episode*>& episodes, double validation_fraction,
                                    std::uint64_t seed) {
  std::vector<preprocess::VehicleKey> vehicles;
  for (const auto* e : episodes) vehicles.emplace_back(e->recording, e->track_id);
  const std::vector<char> held_out = preprocess::FirstSideByVehicle(vehicles, validation_fraction, seed);
  std::vector<int> validation;
  for (int i = 0; i < static_cast<int>(episodes.size()); ++i) {
    if (held_out[i]) validation.push_back(i);
  }
  return validation;
}

}  // namespace aida::training
