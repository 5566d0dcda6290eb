#include "model_io/discretisation.h"

#include "core/error.h"
#include "core/hash.h"

namespace aida::model_io {
namespace {

std::vector<double> ToVector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }
std::vector<double> ToVector(const Eigen::Matrix<double, 1, kNumFeatures>& v) { return {v.data(), v.data() + kNumFeatures}; }

Eigen::Matrix<double, 1, kNumFeatures> FeatureRow(const nlohmann::json& j, const char* key, const std::string& source) {
  const auto values = j.at(key).get<std::vector<double>>();
  if (values.size() != kNumFeatures) throw InputError({source, 0, std::string("discretisation.") + key}, "expected 4 features");
  return Eigen::Map<const Eigen::Matrix<double, 1, kNumFeatures>>(values.data());
}

FeatureSupport SupportFromJson(const nlohmann::json& j, const std::string& source) {
  FeatureSupport s;
  s.quantile = j.at("quantile").get<double>();
  s.low = FeatureRow(j, "low", source);
  s.high = FeatureRow(j, "high", source);
  if (!(s.quantile > 0 && s.quantile < 0.5) || !s.low.allFinite() || !s.high.allFinite() || !(s.low.array() <= s.high.array()).all()) {
    throw InputError({source, 0, "discretisation.support"}, "needs a quantile in (0, 0.5) and finite bounds with low <= high");
  }
  return s;
}

}  // namespace

const char* LabelRuleName(models::ActionLabelRule rule) {
  return rule == models::ActionLabelRule::kNearestMean ? "nearest_mean" : "most_probable";
}

std::string DiscretisationId(const Discretisation& d) {
  Fnv1a64 h;
  const models::GaussianMixture1d& m = d.mixture;
  for (const Eigen::VectorXd* v : {&m.weights, &m.means, &m.variances}) h.Update(v->data(), sizeof(double) * v->size());
  h.Update(d.normalisation.mean.data(), sizeof(double) * kNumFeatures);
  h.Update(d.normalisation.sd.data(), sizeof(double) * kNumFeatures);
  if (d.label_rule != models::ActionLabelRule::kMostProbable) {
    const std::string name = LabelRuleName(d.label_rule);
    h.Update(name.data(), name.size());
  }
  if (d.support.known()) {
    h.Update(&d.support.quantile, sizeof(double));
    h.Update(d.support.low.data(), sizeof(double) * kNumFeatures);
    h.Update(d.support.high.data(), sizeof(double) * kNumFeatures);
  }
  return h.hex();
}

nlohmann::json DiscretisationToJson(const Discretisation& d) {
  nlohmann::json j = {{"id", d.id},
          {"num_components", d.mixture.num_components()},
          {"weights", ToVector(d.mixture.weights)},
          {"means_mps2", ToVector(d.mixture.means)},
          {"variances", ToVector(d.mixture.variances)},
          {"label_rule", LabelRuleName(d.label_rule)},
          {"feature_names", FeatureNames()},
          {"feature_mean", ToVector(d.normalisation.mean)},
          {"feature_sd", ToVector(d.normalisation.sd)},
          {"bic_curve", d.bic_curve}};
  if (d.support.known()) j["support"] = {{"quantile", d.support.quantile}, {"low", ToVector(d.support.low)}, {"high", ToVector(d.support.high)}};
  return j;
}

Discretisation DiscretisationFromJson(const nlohmann::json& j, const std::string& source) {
  Discretisation d;
  try {
    const auto w = j.at("weights").get<std::vector<double>>(), m = j.at("means_mps2").get<std::vector<double>>(),
               v = j.at("variances").get<std::vector<double>>();
    if (w.empty() || w.size() != m.size() || w.size() != v.size()) throw InputError({source, 0, "discretisation"}, "component arrays differ in length");
    if (j.at("feature_names").get<std::vector<std::string>>() != FeatureNames()) {
      throw InputError({source, 0, "discretisation.feature_names"}, "features differ from this build's (gap_m, rel_speed_mps, tau_inv_per_s, speed_mps)");
    }
    d.mixture.weights = Eigen::Map<const Eigen::VectorXd>(w.data(), w.size());
    d.mixture.means = Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
    d.mixture.variances = Eigen::Map<const Eigen::VectorXd>(v.data(), v.size());
    d.normalisation.mean = FeatureRow(j, "feature_mean", source);
    d.normalisation.sd = FeatureRow(j, "feature_sd", source);
    if (!d.mixture.means.allFinite() || !(d.mixture.variances.array() > 0).all() || !(d.mixture.weights.array() > 0).all() ||
        !d.normalisation.mean.allFinite() || !(d.normalisation.sd.array() > 0).all()) {
      throw InputError({source, 0, "discretisation"}, "non-finite or non-positive values");
    }
    if (j.contains("label_rule")) {
      const std::string rule = j["label_rule"].get<std::string>();
      if (rule == LabelRuleName(models::ActionLabelRule::kNearestMean)) {
        d.label_rule = models::ActionLabelRule::kNearestMean;
      } else if (rule != LabelRuleName(models::ActionLabelRule::kMostProbable)) {
        throw InputError({source, 0, "discretisation.label_rule"}, "'" + rule + "' is neither most_probable nor nearest_mean");
      }
    }
    if (j.contains("support")) d.support = SupportFromJson(j["support"], source);
    d.id = j.at("id").get<std::string>();
    if (d.id != DiscretisationId(d)) {
      throw InputError({source, 0, "discretisation.id"}, "id does not match its contents (file edited or corrupted)");
    }
    if (j.contains("bic_curve")) d.bic_curve = j["bic_curve"];
  } catch (const nlohmann::json::exception& e) {
    throw InputError({source, 0, "discretisation"}, std::string("invalid: ") + e.what());
  }
  return d;
}

}  // namespace aida::model_io
