// The model inputs and the action discretisation every model of a run shares: feature names, their
// normalisation, the action Gaussian mixture and its content id, with JSON (de)serialisation. Shared by
// training and the closed loop (no training code here).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "models/action_gmm.h"

namespace aida::model_io {

// Feature order of every model input: BC and AIDA use the first three, IDM uses speed, gap, rel_speed.
inline const std::vector<std::string>& FeatureNames() {
  static const std::vector<std::string> names = {"gap_m", "rel_speed_mps", "tau_inv_per_s", "speed_mps"};
  return names;
}
inline constexpr int kNumFeatures = 4;
inline constexpr int kNumBcFeatures = 3;

struct Normalisation {
  Eigen::Matrix<double, 1, kNumFeatures> mean, sd;
};

// Where the training steps lie, per feature: their `quantile` and 1 - `quantile` quantiles. A model fed inputs
// outside this box is extrapolating beyond its demonstrations; the closed loop counts such steps per model.
struct FeatureSupport {
  double quantile = 0;  // 0: not recorded (files written before the support existed)
  Eigen::Matrix<double, 1, kNumFeatures> low = Eigen::Matrix<double, 1, kNumFeatures>::Zero(), high = low;
  bool known() const { return quantile > 0; }
  // Which of the features x (FeatureNames() order) lie outside: bit k when x[k] < low[k], bit kNumFeatures + k
  // when x[k] > high[k]; 0 inside.
  unsigned Outside(const double (&x)[kNumFeatures]) const {
    unsigned bits = 0;
    for (int k = 0; k < kNumFeatures; ++k) bits |= (x[k] < low[k] ? 1u << k : 0u) | (x[k] > high[k] ? 1u << (kNumFeatures + k) : 0u);
    return bits;
  }
};

// The discretisation every model of a run shares; `id` is a hash of its contents.
struct Discretisation {
  models::GaussianMixture1d mixture;
  Normalisation normalisation;
  // How a step is labelled (models/action_gmm.h); files written before the rule existed are kMostProbable.
  models::ActionLabelRule label_rule = models::ActionLabelRule::kMostProbable;
  FeatureSupport support;
  std::string id;
  nlohmann::json bic_curve;  // candidates and BIC values when K was selected by BIC
  int Label(double accel_mps2) const { return mixture.Label(accel_mps2, label_rule); }
};

const char* LabelRuleName(models::ActionLabelRule rule);  // "most_probable" | "nearest_mean"

nlohmann::json DiscretisationToJson(const Discretisation& d);
Discretisation DiscretisationFromJson(const nlohmann::json& j, const std::string& source);
// The hash of d's mixture, normalisation, label rule and support (not of d.id or d.bic_curve). The rule enters
// it only when it is not kMostProbable and the support only when known, so files written before either
// existed keep their id.
std::string DiscretisationId(const Discretisation& d);

}  // namespace aida::model_io
