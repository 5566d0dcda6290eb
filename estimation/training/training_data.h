// Training data for the driver models: episodes of the dataset's split group and train split, their
// features and discrete action labels, the normalisation statistics and an optional validation hold-out.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model_io/discretisation.h"
#include "models/action_gmm.h"
#include "preprocess/dataset.h"

namespace aida::training {

using model_io::Discretisation;
using model_io::FeatureNames;
using model_io::kNumBcFeatures;
using model_io::kNumFeatures;
using model_io::Normalisation;

struct TrainingEpisode {
  int dataset_episode = 0;
  Eigen::Matrix<double, Eigen::Dynamic, kNumFeatures> features;  // raw (unnormalised), one row per step
  Eigen::VectorXd accel_mps2;
  std::vector<int> actions;  // the discretisation's label per step (Discretisation::Label)
  int num_steps() const { return static_cast<int>(accel_mps2.size()); }
};

struct DiscretisationOptions {
  int fixed_k = 0;         // > 0: no BIC search
  int k_min = 5, k_max = 25;
  int bic_subsample = 20000;  // BIC curve on a seeded subsample; the chosen K is refitted on all data
  std::uint64_t seed = 0;
  // The nearest mean (models/action_gmm.h): the most probable component labelled every step above +1 m/s^2 of
  // the default data with a braking action.
  models::ActionLabelRule label_rule = models::ActionLabelRule::kNearestMean;
  // The support's quantile (model_io::FeatureSupport): 0.1 % of the training steps lie below it per feature
  // and 0.1 % above, so a few tracking outliers do not widen it.
  double support_quantile = 0.001;
};

// Train-split episodes of `group` (default: the dataset's split group).
std::vector<const preprocess::Episode*> TrainEpisodes(const preprocess::Dataset& dataset, const std::string& group = "");

Discretisation FitDiscretisation(const std::vector<const preprocess::Episode*>& episodes, const DiscretisationOptions& o);

std::vector<TrainingEpisode> MakeTrainingEpisodes(const std::vector<const preprocess::Episode*>& episodes,
                                                  const Discretisation& discretisation);

// Indices into `episodes` (sorted) of a seeded validation hold-out of about `validation_fraction` of them, by
// vehicle as the train/test split (preprocess/vehicle_split.h). It depends only on the episodes, the fraction
// and the seed, so every model trained with the same three holds out the same episodes. Empty for fraction 0.
std::vector<int> ValidationEpisodes(const std::vector<const preprocess::Episode*>& episodes, double validation_fraction,
                                    std::uint64_t seed);

}  // namespace aida::training
