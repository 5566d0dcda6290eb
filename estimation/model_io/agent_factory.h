// Agents from model files: what evaluation and the closed loop call to get a driver for a vehicle.
#pragma once

#include <memory>
#include <string>

#include "model_io/model_file.h"
#include "models/agent.h"
#include "models/aida_layout.h"
#include "models/aida_plan.h"

namespace aida::model_io {

// Makes agents of one model. Everything that depends only on the parameters (AIDA's plan: value
// iteration, observation coefficients) is computed once here and shared by the agents it makes.
class AgentFactory {
 public:
  // Throws InputError naming `source` for a model type this build cannot run.
  AgentFactory(ModelFile model, std::string source);
  // A fresh agent with its own state. Its steps do not allocate.
  std::unique_ptr<models::DriverAgent> Make() const;
  const ModelFile& model() const { return model_; }

 private:
  ModelFile model_;
  std::string source_;
  models::SharedParameters parameters_;  // BC models: one copy for all agents
  std::shared_ptr<const models::AidaPlan> aida_plan_;
  models::AidaLayout aida_layout_;
};

// The z-scoring of (gap, rel_speed, tau_inv) a model's discretisation records, as its agents apply it.
models::InputScaling InputScalingOf(const Discretisation& d);

// One agent of `model` (AgentFactory(model, source).Make()).
std::unique_ptr<models::DriverAgent> MakeAgent(const ModelFile& model, const std::string& source);

}  // namespace aida::model_io
