// Versioned model files (JSON): model type, hyperparameters, feature names, normalisation, the full action
// discretisation (with its id), seed, dataset hash, code version, parameters and the training record.
// Loading validates all of it: unknown format or version, unknown model type, wrong parameter count for the
// hyperparameters, NaN/inf parameters, or features other than this build's are InputErrors naming the file.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "model_io/discretisation.h"
#include "models/aida_layout.h"

namespace aida::model_io {

inline constexpr int kModelFormatVersion = 1;

struct ModelFile {
  std::string model_type;          // "idm", "bc-mlp", "bc-rnn", "aida"
  nlohmann::json hyperparameters;  // model-specific (layer sizes, ...)
  Discretisation discretisation;
  std::uint64_t seed = 0;
  std::string data_hash, code_version;
  Eigen::VectorXd parameters;      // flat parameter vector (IDM: v0, tau, d0, a_max, b, sigma)
  nlohmann::json training;         // loss curves, timings, fitted summaries
};

// Expected parameter count for a model type and its hyperparameters (throws InputError when unknown).
Eigen::Index ExpectedParameterCount(const std::string& model_type, const nlohmann::json& hyperparameters,
                                    int num_actions, const std::string& source);

// AIDA hyperparameters of a model file (num_states, horizon, covariance, flow_hidden); the action count comes
// from its discretisation. Throws InputError naming `source` for missing or invalid values.
models::AidaLayout AidaLayoutOf(const nlohmann::json& hyperparameters, int num_actions, const std::string& source);

void WriteModelFile(const std::filesystem::path& path, const ModelFile& model);
ModelFile ReadModelFile(const std::filesystem::path& path);

// Throws InputError naming `path` when the model was trained with another discretisation.
void RequireDiscretisation(const ModelFile& model, const Discretisation& expected, const std::string& path);

}  // namespace aida::model_io
