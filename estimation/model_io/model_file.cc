#include "model_io/model_file.h"

#include <fmt/core.h>

#include <ostream>

#include "core/json_file.h"
#include "core/error.h"
#include "models/aida_plan.h"
#include "models/bc_rnn.h"
#include "models/mlp.h"

namespace aida::model_io {

models::AidaLayout AidaLayoutOf(const nlohmann::json& hp, int num_actions, const std::string& source) {
  models::AidaLayout layout;
  try {
    layout.num_states = hp.at("num_states").get<int>();
    layout.horizon = hp.at("horizon").get<int>();
    layout.flow_hidden = hp.at("flow_hidden").get<int>();
    const std::string covariance = hp.at("covariance").get<std::string>();
    if (covariance == "full") {
      layout.covariance = models::CovarianceType::kFull;
    } else if (covariance == "diagonal") {
      layout.covariance = models::CovarianceType::kDiagonal;
    } else if (covariance == "tied") {
      layout.covariance = models::CovarianceType::kTied;
    } else {
      throw InputError({source, 0, "hyperparameters.covariance"}, "unknown covariance '" + covariance + "' (full, diagonal, tied)");
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError({source, 0, "hyperparameters"}, std::string("invalid AIDA hyperparameters: ") + e.what());
  }
  if (layout.num_states < 1 || layout.horizon < 1 || layout.flow_hidden < 0) {
    throw InputError({source, 0, "hyperparameters"}, "AIDA needs num_states >= 1, horizon >= 1, flow_hidden >= 0");
  }
  layout.num_actions = num_actions;
  layout.obs_dim = kNumBcFeatures;
  return layout;
}

Eigen::Index ExpectedParameterCount(const std::string& model_type, const nlohmann::json& hp, int num_actions,
                                    const std::string& source) {
  try {
    if (model_type == "idm") return 6;
    if (model_type == "bc-mlp") {
      std::vector<int> sizes = {kNumBcFeatures};
      for (int h : hp.at("hidden").get<std::vector<int>>()) sizes.push_back(h);
      sizes.push_back(num_actions);
      return models::MlpLayout(sizes).num_parameters();
    }
    if (model_type == "bc-rnn") {
      return models::BcRnnLayout(kNumBcFeatures, hp.at("gru_hidden").get<int>(), hp.at("head_hidden").get<std::vector<int>>(),
                                 num_actions)
          .num_parameters();
    }
    if (model_type == "aida") return AidaLayoutOf(hp, num_actions, source).num_parameters();
  } catch (const nlohmann::json::exception& e) {
    throw InputError({source, 0, "hyperparameters"}, std::string("invalid: ") + e.what());
  }
  throw InputError({source, 0, "model_type"}, "unknown model type '" + model_type + "' (this build knows idm, bc-mlp, bc-rnn, aida)");
}

void WriteModelFile(const std::filesystem::path& path, const ModelFile& model) {
  const nlohmann::json j = {{"format", "aida-model"},
                            {"format_version", kModelFormatVersion},
                            {"model_type", model.model_type},
                            {"code_version", model.code_version},
                            {"seed", model.seed},
                            {"data_hash", model.data_hash},
                            {"feature_names", FeatureNames()},
                            {"hyperparameters", model.hyperparameters},
                            {"discretisation", DiscretisationToJson(model.discretisation)},
                            {"num_parameters", model.parameters.size()},
                            {"parameters", std::vector<double>(model.parameters.data(), model.parameters.data() + model.parameters.size())},
                            {"training", model.training}};
  WriteJsonFile(path, j, 1);
}

namespace {

// Parameters that parse but make no sense are refused on load: the IDM's must lie in physical ranges
// (a negative headway or a 1e308 m/s desired speed would be driven as given); an AIDA's must give a finite
// plan (probabilities, observation coefficients and Q values), which 1e30 logits or log-sds do not.
void RequireMeaningfulParameters(const ModelFile& m, const std::string& source) {
  if (m.model_type == "idm") {
    struct Range {
      const char* name;
      double lo, hi;
    };
    // v0 m/s, T s, s0 m, a m/s^2, b m/s^2, sigma m/s^2 (the order of the IDM parameter vector). b only
    // scales the braking term, and a very large b switches it off (a "blind" follower, as tests script
    // one), so it is bounded loosely.
    const Range ranges[] = {{"v0_mps", 0.1, 100}, {"tau_s", 0, 20}, {"d0_m", 0, 50}, {"a_max_mps2", 1e-3, 20}, {"b_mps2", 1e-3, 1e6},
                            {"sigma_mps2", 0, 20}};
    for (int k = 0; k < 6; ++k) {
      const double v = m.parameters[k];
      if (v < ranges[k].lo || v > ranges[k].hi) {
        throw InputError({source, 0, std::string("parameters[") + std::to_string(k) + "] (" + ranges[k].name + ")"},
                         fmt::format("{} is outside the physical range [{}, {}]", v, ranges[k].lo, ranges[k].hi));
      }
    }
  } else if (m.model_type == "aida") {
    const models::AidaLayout layout = AidaLayoutOf(m.hyperparameters, static_cast<int>(m.discretisation.mixture.num_components()), source);
    models::AidaPlan plan;
    models::ComputePlan(layout, m.parameters.data(), plan);
    bool finite = plan.initial.allFinite() && plan.log_preference.allFinite() && plan.quadratic.allFinite() && plan.reward.allFinite();
    for (const auto& t : plan.transition) finite = finite && t.allFinite();
    for (const auto& q : plan.q) finite = finite && q.allFinite();
    if (!finite) {
      throw InputError({source, 0, "parameters"}, "the AIDA parameters give non-finite probabilities or values (diverged or corrupted model)");
    }
  }
}

}  // namespace

ModelFile ReadModelFile(const std::filesystem::path& path) {
  const std::string source = path.string();
  const nlohmann::json j = ReadJsonFile(path);
  ModelFile m;
  try {
    if (j.value("format", std::string()) != "aida-model") throw InputError({source, 0, "format"}, "not an AIDA model file");
    const int version = j.at("format_version").get<int>();
    if (version != kModelFormatVersion) {
      throw InputError({source, 0, "format_version"}, "unsupported model format version " + std::to_string(version) +
                                                          " (this build reads version " + std::to_string(kModelFormatVersion) + ")");
    }
    if (j.at("feature_names").get<std::vector<std::string>>() != FeatureNames()) {
      throw InputError({source, 0, "feature_names"}, "model was trained on other features than this build's");
    }
    m.model_type = j.at("model_type").get<std::string>();
    m.hyperparameters = j.at("hyperparameters");
    m.discretisation = DiscretisationFromJson(j.at("discretisation"), source);
    m.seed = j.at("seed").get<std::uint64_t>();
    m.data_hash = j.at("data_hash").get<std::string>();
    m.code_version = j.at("code_version").get<std::string>();
    m.training = j.value("training", nlohmann::json::object());
    const auto values = j.at("parameters").get<std::vector<double>>();
    const Eigen::Index expected = ExpectedParameterCount(
        m.model_type, m.hyperparameters, static_cast<int>(m.discretisation.mixture.num_components()), source);
    if (static_cast<Eigen::Index>(values.size()) != expected) {
      throw InputError({source, 0, "parameters"}, "has " + std::to_string(values.size()) + " values, the " + m.model_type +
                                                      " hyperparameters need " + std::to_string(expected));
    }
    m.parameters = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
    if (!m.parameters.allFinite()) throw InputError({source, 0, "parameters"}, "contains NaN or inf");
    RequireMeaningfulParameters(m, source);
  } catch (const nlohmann::json::exception& e) {
    throw InputError({source, 0, ""}, std::string("invalid model file: ") + e.what());
  }
  return m;
}

void RequireDiscretisation(const ModelFile& model, const Discretisation& expected, const std::string& path) {
  if (model.discretisation.id != expected.id) {
    throw InputError({path, 0, "discretisation.id"}, "model was trained with discretisation " + model.discretisation.id +
                                                         ", this run uses " + expected.id);
  }
}

}  // namespace aida::model_io
