// Small model files for closed-loop tests: an IDM with given parameters, an untrained BC-MLP, and a copy of
// a model file that records a training support.
#pragma once

#include <filesystem>

#include "model_io/discretisation.h"
#include "model_io/model_file.h"
#include "models/idm.h"
#include "models/mlp.h"

namespace aida::testing {

// Three actions (-1, 0, 0.7 m/s^2) and a plausible feature normalisation.
inline model_io::Discretisation SmallDiscretisation() {
  model_io::Discretisation d;
  d.mixture.weights = (Eigen::VectorXd(3) << 0.2, 0.5, 0.3).finished();
  d.mixture.means = (Eigen::VectorXd(3) << -1.0, 0.0, 0.7).finished();
  d.mixture.variances = (Eigen::VectorXd(3) << 0.1, 0.01, 0.05).finished();
  d.normalisation.mean << 20.0, 0.1, 0.0, 8.0;
  d.normalisation.sd << 10.0, 1.5, 0.1, 4.0;
  d.id = model_io::DiscretisationId(d);
  return d;
}

inline model_io::ModelFile ModelBase(const std::string& type) {
  model_io::ModelFile m;
  m.model_type = type;
  m.discretisation = SmallDiscretisation();
  m.data_hash = "0123456789abcdef";
  m.code_version = "test";
  return m;
}

// Writes an IDM model file with `p` (noise sd 0.3) to `path`.
inline void WriteIdmModel(const std::filesystem::path& path, const models::IdmParameters& p) {
  model_io::ModelFile m = ModelBase("idm");
  m.hyperparameters = {{"parameter_names", {"v0_mps", "tau_s", "d0_m", "a_max_mps2", "b_mps2", "sigma_mps2"}}};
  m.parameters.resize(6);
  m.parameters << p.desired_speed_mps, p.time_headway_s, p.min_gap_m, p.max_accel_mps2, p.comfort_decel_mps2, 0.3;
  model_io::WriteModelFile(path, m);
}

// Writes an untrained BC-MLP (hidden 8, 8; weights from `seed`): a stochastic policy over the 3 actions.
inline void WriteRandomMlpModel(const std::filesystem::path& path, std::uint64_t seed) {
  model_io::ModelFile m = ModelBase("bc-mlp");
  m.hyperparameters = {{"hidden", {8, 8}}};
  m.parameters = models::InitialiseMlp(models::MlpLayout({3, 8, 8, 3}), seed);
  model_io::WriteModelFile(path, m);
}

// Copies the model file `from` to `to` with a recorded training support: the speeds low_speed_mps ..
// high_speed_mps, every other feature wide (gap 0-60 m, dv +-20 m/s, tau_inv +-5 1/s).
inline void WriteSupportedModel(const std::filesystem::path& from, const std::filesystem::path& to, double low_speed_mps,
                                double high_speed_mps) {
  model_io::ModelFile m = model_io::ReadModelFile(from);
  m.discretisation.support.quantile = 0.001;
  m.discretisation.support.low << 0.0, -20.0, -5.0, low_speed_mps;
  m.discretisation.support.high << 60.0, 20.0, 5.0, high_speed_mps;
  m.discretisation.id = model_io::DiscretisationId(m.discretisation);
  model_io::WriteModelFile(to, m);
}

}  // namespace aida::testing
