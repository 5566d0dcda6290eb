#include "model_io/agent_factory.h"

#include "core/error.h"
#include "models/aida_agent.h"

namespace aida::model_io {

AgentFactory::AgentFactory(ModelFile model, std::string source) : model_(std::move(model)), source_(std::move(source)) {
  const std::string& type = model_.model_type;
  if (type == "aida") {
    aida_layout_ = AidaLayoutOf(model_.hyperparameters, static_cast<int>(model_.discretisation.mixture.num_components()), source_);
    auto plan = std::make_shared<models::AidaPlan>();
    models::ComputePlan(aida_layout_, model_.parameters.data(), *plan);
    aida_plan_ = std::move(plan);
  } else if (type == "bc-mlp" || type == "bc-rnn") {
    parameters_ = std::make_shared<const Eigen::VectorXd>(model_.parameters);
  } else if (type != "idm") {
    throw InputError({source_, 0, "model_type"}, "no agent for model type '" + type + "' in this build");
  }
}

models::InputScaling InputScalingOf(const Discretisation& d) {
  models::InputScaling scaling;
  scaling.mean = d.normalisation.mean.head<3>().transpose();
  scaling.sd = d.normalisation.sd.head<3>().transpose();
  return scaling;
}

std::unique_ptr<models::DriverAgent> AgentFactory::Make() const {
  const ModelFile& model = model_;
  const Discretisation& d = model.discretisation;
  const models::InputScaling scaling = InputScalingOf(d);
  const int num_actions = static_cast<int>(d.mixture.num_components());
  if (model.model_type == "idm") {
    const Eigen::VectorXd& p = model.parameters;
    return std::make_unique<models::IdmAgent>(models::IdmParameters{p[0], p[1], p[2], p[3], p[4]});
  }
  if (model.model_type == "bc-mlp") {
    std::vector<int> sizes = {kNumBcFeatures};
    for (int h : model.hyperparameters.at("hidden").get<std::vector<int>>()) sizes.push_back(h);
    sizes.push_back(num_actions);
    return std::make_unique<models::BcMlpAgent>(models::MlpLayout(sizes), parameters_, scaling, d.mixture.means);
  }
  if (model.model_type == "bc-rnn") {
    const models::BcRnnLayout layout(kNumBcFeatures, model.hyperparameters.at("gru_hidden").get<int>(),
                                     model.hyperparameters.at("head_hidden").get<std::vector<int>>(), num_actions);
    return std::make_unique<models::BcRnnAgent>(layout, parameters_, scaling, d.mixture.means);
  }
  return std::make_unique<models::AidaAgent>(aida_layout_, aida_plan_, scaling, d.mixture.means);
}

std::unique_ptr<models::DriverAgent> MakeAgent(const ModelFile& model, const std::string& source) {
  return AgentFactory(model, source).Make();
}

}  // namespace aida::model_io
