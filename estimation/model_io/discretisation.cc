#include "model_io/discretisation.h"

#include "core/error.h"
#include "core/hash.h"

namespace aida::model_io {
namespace {

std::vector<double> ToVector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

const char* LabelRuleName(models::ActionLabelRule rule) {
  return rule == models::ActionLabelRule::kNearestMean ? "nearest_mean" : "most_probable";
}

std::string DiscretisationId(const models::GaussianMixture1d& m, const Normalisation& n, models::ActionLabelRule rule) {
  Fnv1a64 h;
  for (const Eigen::VectorXd* v : {&m.weights, &m.means, &m.variances}) h.Update(v->data(), sizeof(double) * v->size());
  h.Update(n.mean.data(), sizeof(double) * kNumFeatures);
  h.Update(n.sd.data(), sizeof(double) * kNumFeatures);
  if (rule != models::ActionLabelRule::kMostProbable) {
    const std::string name = LabelRuleName(rule);
    h.Update(name.data(), name.size());
  }
  return h.hex();
}

nlohmann::json DiscretisationToJson(const Discretisation& d) {
  return {{"id", d.id},
          {"num_components", d.mixture.num_components()},
          {"weights", ToVector(d.mixture.weights)},
          {"means_mps2", ToVector(d.mixture.means)},
          {"variances", ToVector(d.mixture.variances)},
          {"label_rule", LabelRuleName(d.label_rule)},
          {"feature_names", FeatureNames()},
          {"feature_mean", std::vector<double>(d.normalisation.mean.data(), d.normalisation.mean.data() + kNumFeatures)},
          {"feature_sd", std::vector<double>(d.normalisation.sd.data(), d.normalisation.sd.data() + kNumFeatures)},
          {"bic_curve", d.bic_curve}};
}

Discretisation DiscretisationFromJson(const nlohmann::json& j, const std::string& source) {
  Discretisation d;
  try {
    const auto w = j.at("weights").get<std::vector<double>>(), m = j.at("means_mps2").get<std::vector<double>>(),
               v = j.at("variances").get<std::vector<double>>();
    const auto fm = j.at("feature_mean").get<std::vector<double>>(), fs = j.at("feature_sd").get<std::vector<double>>();
    if (w.empty() || w.size() != m.size() || w.size() != v.size()) throw InputError({source, 0, "discretisation"}, "component arrays differ in length");
    if (fm.size() != kNumFeatures || fs.size() != kNumFeatures) throw InputError({source, 0, "discretisation.feature_mean"}, "expected 4 features");
    if (j.at("feature_names").get<std::vector<std::string>>() != FeatureNames()) {
      throw InputError({source, 0, "discretisation.feature_names"}, "features differ from this build's (gap_m, rel_speed_mps, tau_inv_per_s, speed_mps)");
    }
    d.mixture.weights = Eigen::Map<const Eigen::VectorXd>(w.data(), w.size());
    d.mixture.means = Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
    d.mixture.variances = Eigen::Map<const Eigen::VectorXd>(v.data(), v.size());
    for (int k = 0; k < kNumFeatures; ++k) {
      d.normalisation.mean[k] = fm[k];
      d.normalisation.sd[k] = fs[k];
    }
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
    d.id = j.at("id").get<std::string>();
    if (d.id != DiscretisationId(d.mixture, d.normalisation, d.label_rule)) {
      throw InputError({source, 0, "discretisation.id"}, "id does not match its contents (file edited or corrupted)");
    }
    if (j.contains("bic_curve")) d.bic_curve = j["bic_curve"];
  } catch (const nlohmann::json::exception& e) {
    throw InputError({source, 0, "discretisation"}, std::string("invalid: ") + e.what());
  }
  return d;
}

}  // namespace aida::model_io
