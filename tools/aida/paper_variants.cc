#include "paper_variants.h"

#include <fmt/core.h>

#include <optional>

#include "core/error.h"
#include "core/number_text.h"
#include "training/aida_trainer.h"

namespace aida::cli::paper {
namespace {

// Parameter counts of the paper's appendix (Table of hyperparameters).
constexpr int kPaperIdm = 6, kPaperBcMlp = 4125, kPaperBcRnn = 6465, kPaperAida = 7670;

const std::vector<ModelVariant>& Registry() {
  static const std::vector<ModelVariant> variants = {
      {"idm", "IDM", "idm", {}, false, kPaperIdm, "Intelligent Driver Model, Gaussian action noise, Ceres maximum likelihood"},
      {"idm-trajectory", "IDM traj.", "idm", {"--fit", "trajectory"}, false, kPaperIdm,
       "IDM calibrated in closed loop behind the recorded leads (spacing RMSE; Punzo et al. 2021)"},
      {"bc-mlp", "BC-MLP", "bc-mlp", {}, false, kPaperBcMlp, "behaviour cloning, MLP 40-40-40"},
      {"bc-rnn", "BC-RNN", "bc-rnn", {}, false, kPaperBcRnn, "behaviour cloning, GRU 30 + MLP 30-30-30"},
      {"aida", "AIDA", "aida", {}, false, kPaperAida, "the paper's AIDA: S = 20, H = 30, full covariance, MADE flow 2 x 30"},
      {"aida-gauss", "AIDA Gaussian", "aida", {"--flow-hidden", "0"}, false, 0, "no flow: per-state Gaussians only"},
      {"aida-s10", "AIDA S=10", "aida", {"--states", "10"}, false, 0, "10 hidden states"},
      {"aida-s30", "AIDA S=30", "aida", {"--states", "30"}, false, 0, "30 hidden states"},
      {"aida-h10", "AIDA H=10", "aida", {"--horizon", "10"}, false, 0, "planning horizon 1 s"},
      {"aida-k15", "AIDA K=15", "aida", {}, true, 0, "K = 15 actions as in the paper instead of BIC's"},
      {"aida-diag", "AIDA diag", "aida", {"--covariance", "diagonal"}, false, 0, "diagonal covariances"},
      {"aida-pred5", "AIDA pred5", "aida", {"--prediction-steps", "5", "--prediction-weight", "0.2"}, false, 0,
       "the authors' code's 5-step observation prediction term, weight 0.2"},
  };
  return variants;
}

constexpr const char* kLambdaPrefix = "aida-lambda";

}  // namespace

std::vector<std::string> AblationVariants() { return {"aida-gauss", "aida-s10", "aida-s30", "aida-h10", "aida-k15", "aida-diag", "aida-pred5"}; }

std::vector<std::string> LambdaSweepVariants() {
  return {"aida-lambda0.05", "aida-lambda0.1", "aida-lambda0.2", "aida-lambda0.5", "aida-lambda1"};
}

ModelVariant VariantByName(const std::string& name) {
  for (const ModelVariant& v : Registry()) {
    if (v.name == name) return v;
  }
  if (name.rfind(kLambdaPrefix, 0) == 0) {
    const std::string value = name.substr(std::string(kLambdaPrefix).size());
    const std::optional<double> lambda = ParseFiniteNumber(value);
    if (lambda && *lambda > 0) {
      return {name, fmt::format("AIDA λ={}", value), "aida", {"--lambda", value}, false, 0,
              fmt::format("observation weight lambda = {} (default {})", value, training::kDefaultLambda)};
    }
  }
  std::string known;
  for (const ModelVariant& v : Registry()) known += (known.empty() ? "" : ", ") + v.name;
  throw InputError({"--models", 0, name}, "unknown model (" + known + ", aida-lambda<x>)");
}

std::string DisplayName(const std::string& model) {
  try {
    return VariantByName(model).display;
  } catch (const InputError&) {
    return model;
  }
}

std::vector<std::vector<std::string>> SeedRunCommands(const SeedRunSpec& r) {
  const std::string seed = std::to_string(r.seed);
  std::vector<std::string> train = {r.aida, "train", "-q", "--model", r.model_type, "--data", r.data, "--discretisation", r.discretisation,
                                    "--seed", seed, "--out", r.model_file};
  train.insert(train.end(), r.train_args.begin(), r.train_args.end());
  return {train,
          {r.aida, "evaluate", "offline", "-q", "--data", r.data, "--model", r.model_file, "--out", r.dir, "--seed", seed, "--trace-seed", "0",
           "--samples", std::to_string(r.samples)},
          {r.aida, "evaluate", "online", "--data", r.data, "--model", r.model_file, "--out", r.dir, "--seed", seed, "--episodes",
           std::to_string(r.episodes)}};
}

}  // namespace aida::cli::paper
