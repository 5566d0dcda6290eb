// The models `aida paper` can run: the paper's four (its protocol) and named AIDA variants for the ablations
// the paper fixes and the observation-weight sweep. A variant is a model type plus extra `aida train`
// options, so every variant is trained, evaluated and reported exactly like the protocol's models.
#pragma once

#include <string>
#include <vector>

namespace aida::cli::paper {

struct ModelVariant {
  std::string name;                     // run name and --models key, e.g. "aida-s10"
  std::string display;                  // e.g. "AIDA S=10"
  std::string model_type;               // idm | bc-mlp | bc-rnn | aida
  std::vector<std::string> train_args;  // appended to `aida train`
  bool k15 = false;                     // trained on the K = 15 discretisation (the paper's K) instead of BIC's
  int paper_parameters = 0;             // the paper's parameter count (appendix), 0 when the paper has none
  std::string what;                     // one line for the report
};

// The paper's models in its order; the protocol's default.
inline const std::vector<std::string> kProtocolModels = {"idm", "bc-mlp", "bc-rnn", "aida"};
inline const std::string kAida = "aida";

// `aida paper --ablation`: one factor changed at a time from the paper's AIDA (S = 20, H = 30, K by BIC, full
// covariance, flow): the Gaussian-only observation model, S in {10, 30}, H = 10, K = 15, diagonal covariance.
std::vector<std::string> AblationVariants();

// `aida paper --lambda-sweep`: lambda in {0.05, 0.1, 0.2, 0.5, 1} (the default 0.2 is the protocol's AIDA).
std::vector<std::string> LambdaSweepVariants();

// The variant called `name`: a protocol model, an ablation, or "aida-lambda<x>" for any x > 0. InputError
// naming --models for anything else.
ModelVariant VariantByName(const std::string& name);

std::string DisplayName(const std::string& model);  // "IDM", "BC-MLP", ..., "AIDA S=10"

// One (model, seed) run as the protocol runs it: `aida train` (with `train_args` after the common options),
// `aida evaluate offline` (the traced episodes shared by every seed, --samples sampled actions per step) and
// `aida evaluate online` (--episodes per lane group), writing into `dir`. Shared by `aida paper` and
// `aida sweep`, whose runs must be evaluated alike.
struct SeedRunSpec {
  std::string aida, model_type, data, discretisation;
  int seed = 0;
  std::string model_file, dir;
  std::vector<std::string> train_args;
  int samples = 30, episodes = 100;
};
std::vector<std::vector<std::string>> SeedRunCommands(const SeedRunSpec& run);

}  // namespace aida::cli::paper
