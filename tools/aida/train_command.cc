// `aida discretise` and `aida train --model idm|bc-mlp`: the action discretisation and the baselines.
#include <fmt/core.h>
#include <fmt/format.h>

#include <chrono>

#include <filesystem>
#include <map>
#include <ostream>

#include "command.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "core/error.h"
#include "core/random.h"
#include "training/bc_mlp_trainer.h"
#include "training/idm_fit.h"
#include "training/aida_trainer.h"
#include "model_io/model_file.h"
#include "common/cli_checks.h"
#include "core/code_version.h"

namespace aida::cli {
namespace {

namespace fs = std::filesystem;

struct DiscretiseArgs {
  std::string data, out;
  int k = 0, k_min = 5, k_max = 25;
  std::uint64_t seed = 0;
  models::ActionLabelRule label_rule = models::ActionLabelRule::kNearestMean;
};

struct TrainArgs {
  std::string data, model, out, discretisation;
  std::string idm_fit = "one-step", idm_loss = "gaussian";
  std::uint64_t seed = 0;
  int epochs = -1, batch = 100, k = 0;
  double lr = -1, validation_fraction = 0.0, clip_norm = 10.0, weight_decay = 0.0;
  std::uint64_t validation_seed = 0;
  bool quiet = false;
  // AIDA
  int states = 20, horizon = 30, flow_hidden = 30;
  std::string covariance = "full";
  double lambda = training::kDefaultLambda, flow_lr = 1e-3;
  int prediction_steps = 0;
  double prediction_weight = 0;
};

// The optimiser settings every trained model shares, from the command line.
training::TrainOptions TrainOptionsOf(const TrainArgs& a, double default_lr, const std::vector<int>& validation) {
  training::TrainOptions o;
  o.epochs = a.epochs > 0 ? a.epochs : 500;
  o.batch_episodes = a.batch;
  o.validation = validation;
  o.adam.learning_rate = a.lr > 0 ? a.lr : default_lr;
  o.adam.clip_norm = a.clip_norm;
  o.adam.weight_decay = a.weight_decay;
  o.seed = a.seed;
  o.progress = !a.quiet;
  return o;
}

nlohmann::json TrainingRecord(const TrainArgs& a, const training::TrainOptions& o, const training::TrainResult& r) {
  return {{"epochs", o.epochs}, {"batch_episodes", o.batch_episodes}, {"learning_rate", o.adam.learning_rate},
          {"clip_norm", o.adam.clip_norm}, {"weight_decay", o.adam.weight_decay},
          {"validation_fraction", a.validation_fraction}, {"validation_seed", a.validation_seed}, {"train_episodes", r.num_train_episodes},
          {"validation_episodes", r.num_validation_episodes}, {"train_loss", r.train_loss},
          {"validation_loss", r.validation_loss}, {"wall_s", r.wall_s}};
}

// The IDM fit's starting point: the defaults for seed 0; for other seeds each parameter scaled by
// exp(U(-0.5, 0.5)), the paper's "different initialisations" (a least-squares fit has no other randomness).
models::IdmParameters IdmInitialGuess(std::uint64_t seed) {
  models::IdmParameters p;
  if (seed == 0) return p;
  std::mt19937_64 rng(seed);
  for (double* v : {&p.desired_speed_mps, &p.time_headway_s, &p.min_gap_m, &p.max_accel_mps2, &p.comfort_decel_mps2}) {
    *v *= std::exp(Uniform01(rng) - 0.5);
  }
  return p;
}

training::Discretisation LoadOrFitDiscretisation(const std::string& path, const preprocess::Dataset& dataset, int k,
                                                 std::uint64_t seed) {
  if (!path.empty()) return model_io::DiscretisationFromJson(ReadJsonFile(path), path);
  training::DiscretisationOptions o;
  o.fixed_k = k;
  o.seed = seed;
  return training::FitDiscretisation(training::TrainEpisodes(dataset), o);
}

void PrintDiscretisation(const training::Discretisation& d) {
  fmt::print("  action discretisation {}: K = {} components, labels by {}, means (m/s^2):", d.id, d.mixture.num_components(),
             model_io::LabelRuleName(d.label_rule));
  for (Eigen::Index c = 0; c < d.mixture.num_components(); ++c) fmt::print(" {:.2f}", d.mixture.means[c]);
  fmt::print("\n");
  if (d.support.known()) {
    fmt::print("  training support ({:g}-{:g} quantiles; the closed loop counts steps outside it):", d.support.quantile, 1 - d.support.quantile);
    for (int k = 0; k < model_io::kNumFeatures; ++k) {
      fmt::print(" {} {:.3g}..{:.3g}", model_io::FeatureNames()[k], d.support.low[k], d.support.high[k]);
    }
    fmt::print("\n");
  }
  if (!d.bic_curve.is_null()) {
    fmt::print("  BIC curve (paper found K = 15):");
    const auto ks = d.bic_curve["k"].get<std::vector<int>>();
    const auto bic = d.bic_curve["bic"].get<std::vector<double>>();
    for (std::size_t i = 0; i < ks.size(); ++i) fmt::print(" K{}={:.0f}", ks[i], bic[i]);
    fmt::print("\n");
    // A minimum on the edge of the searched range is not an optimum the data chose; and an action maps to
    // its component's mean, so the extreme means bound what the models can do.
    const int best = d.mixture.num_components();
    if (!ks.empty() && (best == ks.front() || best == ks.back())) {
      fmt::print("  warning: BIC's minimum is at the edge of the search (K = {} of {}..{}); the actions span only {:.2f} to {:.2f} m/s^2 "
                 "(fix K with --k to widen them)\n",
                 best, ks.front(), ks.back(), d.mixture.means.minCoeff(), d.mixture.means.maxCoeff());
    }
  }
}

int RunDiscretise(const DiscretiseArgs& a) {
  RequireWritableFile(a.out, "--out");
  const preprocess::Dataset dataset = preprocess::ReadDataset(a.data);
  training::DiscretisationOptions o;
  o.fixed_k = a.k;
  o.k_min = a.k_min;
  o.k_max = a.k_max;
  o.seed = a.seed;
  o.label_rule = a.label_rule;
  const training::Discretisation d = training::FitDiscretisation(training::TrainEpisodes(dataset), o);
  WriteJsonFile(a.out, model_io::DiscretisationToJson(d), 1);
  PrintDiscretisation(d);
  fmt::print("  -> {}\n", a.out);
  return kExitOk;
}

int RunTrain(const TrainArgs& a) {
  RequireWritableFile(a.out, "--out");
  training::IdmFitOptions idm_options = training::ParseIdmLoss(a.idm_loss, "--loss");  // checked before any work
  const preprocess::Dataset dataset = preprocess::ReadDataset(a.data);
  model_io::ModelFile model;
  model.model_type = a.model;
  model.seed = a.seed;
  model.data_hash = dataset.content_hash;
  model.code_version = aida::CodeVersion();
  model.discretisation = LoadOrFitDiscretisation(a.discretisation, dataset, a.k, a.seed);
  const auto episodes = training::TrainEpisodes(dataset);
  if (episodes.empty()) throw InputError({a.data, 0, "episodes"}, "no training episodes in the split group");
  const std::vector<training::TrainingEpisode> data = training::MakeTrainingEpisodes(episodes, model.discretisation);
  // The hold-out depends on the episodes, the fraction and --validation-seed only: the same for every model.
  const std::vector<int> validation = training::ValidationEpisodes(episodes, a.validation_fraction, a.validation_seed);
  std::vector<char> held_out(data.size(), 0);
  for (int i : validation) held_out[i] = 1;
  long steps = 0;
  for (const auto& e : data) steps += e.num_steps();
  fmt::print("aida train {}: {} training episodes, {} steps, seed {}{}\n", a.model, data.size() - validation.size(), steps, a.seed,
             validation.empty() ? "" : fmt::format(" ({} episodes held out for validation)", validation.size()));
  PrintDiscretisation(model.discretisation);

  if (a.model == "idm") {
    std::vector<training::IdmSample> samples, validation_samples;
    for (std::size_t i = 0; i < data.size(); ++i) {
      const auto& e = data[i];
      for (int t = 0; t < e.num_steps(); ++t) {
        (held_out[i] ? validation_samples : samples).push_back({e.features(t, 3), e.features(t, 0), e.features(t, 1), e.accel_mps2[t]});
      }
    }
    const auto start = std::chrono::steady_clock::now();
    idm_options.initial = IdmInitialGuess(a.seed);
    const models::IdmParameters& initial = idm_options.initial;
    training::IdmFitResult fit;
    if (a.idm_fit == "trajectory") {
      std::vector<training::IdmTrajectory> trajectories;
      for (std::size_t i = 0; i < data.size(); ++i) {
        if (held_out[i]) continue;
        const preprocess::Episode& e = *episodes[i];
        training::IdmTrajectory t;
        t.initial_speed_mps = e.steps(0, preprocess::kSpeed);
        for (int k = 0; k < e.num_steps(); ++k) {
          t.ego_s_m.push_back(e.steps(k, preprocess::kEgoS));
          t.gap_m.push_back(e.steps(k, preprocess::kGap));
          t.lead_speed_mps.push_back(e.steps(k, preprocess::kLeadSDot));
        }
        trajectories.push_back(std::move(t));
      }
      fit = training::FitIdmTrajectories(trajectories, samples, idm_options);
    } else {
      fit = training::FitIdm(samples, idm_options);
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const auto& p = fit.parameters;
    const auto& se = fit.standard_errors;
    model.parameters.resize(6);
    model.parameters << p.desired_speed_mps, p.time_headway_s, p.min_gap_m, p.max_accel_mps2, p.comfort_decel_mps2, fit.noise_sd_mps2;
    model.hyperparameters = {{"parameter_names", {"v0_mps", "tau_s", "d0_m", "a_max_mps2", "b_mps2", "sigma_mps2"}}};
    model.training = {{"method", a.idm_fit == "trajectory" ? "closed-loop spacing least squares (Ceres, log-parameters)"
                                                           : "one-step Gaussian maximum likelihood (Ceres Levenberg-Marquardt, log-parameters)"},
                      {"fit", a.idm_fit},
                      {"loss", a.idm_loss},
                      {"spacing_rmse_m", fit.spacing_rmse_m},
                      {"on_bounds", fit.on_bounds},
                      {"initial", {initial.desired_speed_mps, initial.time_headway_s, initial.min_gap_m, initial.max_accel_mps2,
                                   initial.comfort_decel_mps2}},
                      {"converged", fit.converged},
                      {"iterations", fit.iterations},
                      {"mean_log_likelihood", fit.mean_log_likelihood},
                      {"standard_errors", {se.desired_speed_mps, se.time_headway_s, se.min_gap_m, se.max_accel_mps2, se.comfort_decel_mps2}},
                      {"covariance_ok", fit.covariance_ok},
                      {"train_steps", samples.size()},
                      {"validation_fraction", a.validation_fraction},
                      {"validation_seed", a.validation_seed},
                      {"validation_steps", validation_samples.size()},
                      {"wall_s", wall_s}};
    fmt::print("  {:<8} {:>10} {:>10} {:>8}\n", "param", "fit", "std err", "paper");
    const char* names[] = {"v0", "tau", "d0", "a_max", "b"};
    const double values[] = {p.desired_speed_mps, p.time_headway_s, p.min_gap_m, p.max_accel_mps2, p.comfort_decel_mps2};
    const double errors[] = {se.desired_speed_mps, se.time_headway_s, se.min_gap_m, se.max_accel_mps2, se.comfort_decel_mps2};
    const double paper[] = {12.2, 0.83, 1.07, 0.21, 2.68};
    for (int k = 0; k < 5; ++k) fmt::print("  {:<8} {:>10.3f} {:>10.4f} {:>8.2f}\n", names[k], values[k], errors[k], paper[k]);
    fmt::print("  {:<8} {:>10.3f} {:>10} {:>8.2f}\n", "sigma", fit.noise_sd_mps2, "", 0.46);
    if (a.idm_fit == "trajectory") fmt::print("  closed-loop spacing RMSE {:.3f} m\n", fit.spacing_rmse_m);
    fmt::print("  converged {}, {} iterations, {:.3f} s{}\n", fit.converged, fit.iterations, wall_s,
               fit.on_bounds.empty() ? std::string() : fmt::format("; ON A BOUND: {}", fmt::join(fit.on_bounds, ", ")));
  } else if (a.model == "bc-mlp" || a.model == "bc-rnn") {
    const int num_actions = static_cast<int>(model.discretisation.mixture.num_components());
    const training::TrainOptions o = TrainOptionsOf(a, 1e-3, validation);
    training::TrainResult r;
    Eigen::Index num_parameters = 0;
    int paper_count = 0;
    if (a.model == "bc-mlp") {
      const std::vector<int> hidden = {40, 40, 40};
      std::vector<int> sizes = {training::kNumBcFeatures};
      sizes.insert(sizes.end(), hidden.begin(), hidden.end());
      sizes.push_back(num_actions);
      const models::MlpLayout layout(sizes);
      r = training::TrainBcMlp(layout, data, model.discretisation.normalisation, o);
      model.hyperparameters = {{"hidden", hidden}, {"activation", "relu"}, {"inputs", {"gap_m", "rel_speed_mps", "tau_inv_per_s"}}};
      num_parameters = layout.num_parameters();
      paper_count = 4125;
    } else {
      const int gru_hidden = 30;
      const std::vector<int> head_hidden = {30, 30, 30};
      const models::BcRnnLayout layout(training::kNumBcFeatures, gru_hidden, head_hidden, num_actions);
      r = training::TrainBcRnn(layout, data, model.discretisation.normalisation, o);
      model.hyperparameters = {{"gru_hidden", gru_hidden}, {"head_hidden", head_hidden}, {"activation", "relu"},
                               {"inputs", {"gap_m", "rel_speed_mps", "tau_inv_per_s"}}};
      num_parameters = layout.num_parameters();
      paper_count = 6465;
    }
    model.parameters = r.parameters;
    model.training = TrainingRecord(a, o, r);
    fmt::print("  parameters {} (paper {}), final train NLL {:.4f}{}, {:.1f} s\n", num_parameters, paper_count, r.train_loss.back(),
               r.validation_loss.empty() ? "" : fmt::format(", validation NLL {:.4f}", r.validation_loss.back()), r.wall_s);
  } else if (a.model == "aida") {
    training::AidaTrainOptions o = training::DefaultAidaTrainOptions();
    o.train = TrainOptionsOf(a, 0.01, validation);
    if ((a.prediction_steps > 0) != (a.prediction_weight > 0)) {
      throw InputError({"", 0, "--prediction-steps"}, "the prediction term needs both --prediction-steps and --prediction-weight above 0");
    }
    o.weights = {a.lambda, a.prediction_steps, a.prediction_weight};
    o.flow_learning_rate = a.flow_lr;
    model.hyperparameters = {{"num_states", a.states}, {"horizon", a.horizon}, {"covariance", a.covariance},
                             {"flow_hidden", a.flow_hidden}, {"lambda", a.lambda},
                             {"prediction_steps", a.prediction_steps}, {"prediction_weight", a.prediction_weight},
                             {"inputs", {"gap_m", "rel_speed_mps", "tau_inv_per_s"}}};
    o.layout = model_io::AidaLayoutOf(model.hyperparameters, static_cast<int>(model.discretisation.mixture.num_components()), "--states/--horizon/--covariance/--flow-hidden");
    const auto sequences = training::AidaSequences(data, model.discretisation.normalisation);
    const training::AidaTrainResult r = training::TrainAida(sequences, o);
    model.parameters = r.train.parameters;
    model.training = TrainingRecord(a, o.train, r.train);
    model.training["flow_learning_rate"] = o.flow_learning_rate;
    model.training["policy_nll_per_step"] = r.final_policy_nll_per_step;
    model.training["observation_nll_per_step"] = r.final_observation_nll_per_step;
    if (o.weights.has_prediction()) model.training["prediction_nll_per_step"] = r.final_prediction_nll_per_step;
    fmt::print("  parameters {} (paper 7670), S = {}, A = {}, H = {}, covariance {}, flow {}\n", o.layout.num_parameters(),
               o.layout.num_states, o.layout.num_actions, o.layout.horizon, a.covariance,
               a.flow_hidden > 0 ? "MADE " + std::to_string(a.flow_hidden) : std::string("off"));
    fmt::print("  last epoch: train loss {:.4f}{} per step; {:.1f} s\n", r.train.train_loss.back(),
               r.train.validation_loss.empty() ? "" : fmt::format(", validation loss {:.4f}", r.train.validation_loss.back()), r.train.wall_s);
    fmt::print("  final model on all training episodes: action NLL {:.4f} + lambda x observation NLL {:.4f} per step{}\n",
               r.final_policy_nll_per_step, r.final_observation_nll_per_step,
               o.weights.has_prediction() ? fmt::format(" + mu x {}-step prediction NLL {:.4f} per predicted step", a.prediction_steps,
                                                        r.final_prediction_nll_per_step)
                                          : std::string());
  } else {
    throw InputError({"", 0, "--model"}, "unknown model '" + a.model + "' (available: idm, bc-mlp, bc-rnn, aida)");
  }
  model_io::WriteModelFile(a.out, model);
  fmt::print("  model -> {}\n", a.out);
  return kExitOk;
}

}  // namespace

CommandRunner RegisterDiscretise(CLI::App& app) {
  auto a = std::make_shared<DiscretiseArgs>();
  CLI::App* cmd = app.add_subcommand("discretise", "fit the action Gaussian mixture (K by BIC) on training accelerations");
  cmd->add_option("--data", a->data, "dataset file")->required();
  cmd->add_option("--out,-o", a->out, "discretisation JSON to write")->required();
  cmd->add_option("--k", a->k, "fix the number of components (default: BIC)");
  cmd->add_option("--k-min", a->k_min, "smallest K of the BIC search")->capture_default_str();
  cmd->add_option("--k-max", a->k_max, "largest K of the BIC search")->capture_default_str();
  cmd->add_option("--seed", a->seed, "seed of k-means++ and the BIC subsample")->capture_default_str();
  cmd->add_option("--label", a->label_rule,
                  "how a step's acceleration is labelled: nearest-mean (the component with the nearest mean: monotone in the "
                  "acceleration) or most-probable (its most probable component, the rule before 2026-12-21: it can be a wider "
                  "component of the other sign)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, models::ActionLabelRule>{
          {"most-probable", models::ActionLabelRule::kMostProbable}, {"nearest-mean", models::ActionLabelRule::kNearestMean}}))
      ->default_str("nearest-mean");
  cmd->get_option("--k")->check(aida::cli_checks::IntegerIn(1, 100));
  cmd->get_option("--k-min")->check(aida::cli_checks::IntegerIn(1, 100));
  cmd->get_option("--k-max")->check(aida::cli_checks::IntegerIn(1, 100));
  cmd->get_option("--seed")->check(aida::cli_checks::Seed());
  return [a] { return RunDiscretise(*a); };
}

CommandRunner RegisterTrain(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand("train", "train a driver model on a dataset");
  cmd->add_option("--data", a->data, "dataset file")->required();
  cmd->add_option("--model", a->model, "idm | bc-mlp | bc-rnn | aida")->required()->check(CLI::IsMember({"idm", "bc-mlp", "bc-rnn", "aida"}));
  cmd->add_option("--out,-o", a->out, "model file to write")->required();
  cmd->add_option("--seed", a->seed, "seed of every random choice")->capture_default_str();
  cmd->add_option("--discretisation", a->discretisation, "discretisation JSON from `aida discretise` (default: fit here)");
  cmd->add_option("--k", a->k, "fixed K when fitting the discretisation here (default: BIC)");
  cmd->add_option("--epochs", a->epochs, "epochs (default: 500)");
  cmd->add_option("--batch", a->batch, "episodes per mini-batch")->capture_default_str();
  cmd->add_option("--lr", a->lr, "learning rate (default: 0.001 for BC, 0.01 for AIDA)");
  cmd->add_option("--fit", a->idm_fit,
                  "IDM: one-step (the paper's Gaussian maximum likelihood of the accelerations) | trajectory (closed loop behind the "
                  "recorded lead, spacing RMSE)")
      ->capture_default_str()
      ->check(CLI::IsMember({"one-step", "trajectory"}));
  cmd->add_option("--loss", a->idm_loss, "IDM: gaussian | huber:DELTA | cauchy:DELTA (robust loss on the residuals)")->capture_default_str();
  cmd->add_option("--states", a->states, "AIDA: number of hidden states S")->capture_default_str();
  cmd->add_option("--horizon", a->horizon, "AIDA: planning horizon H in 0.1 s steps")->capture_default_str();
  cmd->add_option("--covariance", a->covariance, "AIDA: full | diagonal | tied")->capture_default_str();
  cmd->add_option("--flow-hidden", a->flow_hidden, "AIDA: MADE flow hidden units (paper 30; 0: Gaussian observations only, the aida-gauss ablation)")->capture_default_str();
  cmd->add_option("--flow-lr", a->flow_lr, "AIDA: learning rate of the flow")->capture_default_str();
  cmd->add_option("--lambda", a->lambda, "AIDA: weight of the observation likelihood (default: the authors' code's 0.2)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--prediction-steps", a->prediction_steps,
                  "AIDA: k of the authors' code's k-step observation prediction term (their 5; 0: off, as in the paper)")
      ->capture_default_str()
      ->check(CLI::Range(0, 50));
  cmd->add_option("--prediction-weight", a->prediction_weight, "AIDA: weight mu of the k-step prediction term (the authors' code: 0.2)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--clip-norm", a->clip_norm, "gradient-norm clip")->capture_default_str();
  cmd->add_option("--weight-decay", a->weight_decay, "AdamW decoupled weight decay")->capture_default_str();
  cmd->add_option("--validation-fraction", a->validation_fraction,
                  "share of training episodes held out, by vehicle, for a validation curve (paper: 0, every model trains on the whole split)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.9));
  cmd->add_option("--validation-seed", a->validation_seed, "seed of the hold-out (not --seed: every model and seed holds out the same episodes)")
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", a->quiet, "no progress output");
  cmd->get_option("--seed")->check(aida::cli_checks::Seed());
  cmd->get_option("--k")->check(aida::cli_checks::IntegerIn(1, 100));
  cmd->get_option("--epochs")->check(aida::cli_checks::IntegerIn(1));
  cmd->get_option("--batch")->check(aida::cli_checks::IntegerIn(1));
  cmd->get_option("--lr")->check(aida::cli_checks::FinitePositive());
  cmd->get_option("--states")->check(aida::cli_checks::IntegerIn(1, 1000));
  cmd->get_option("--horizon")->check(aida::cli_checks::IntegerIn(1, 10000));
  cmd->get_option("--flow-hidden")->check(aida::cli_checks::IntegerIn(0, 10000));
  cmd->get_option("--flow-lr")->check(aida::cli_checks::FinitePositive());
  cmd->get_option("--lambda")->check(aida::cli_checks::FiniteIn(0));
  cmd->get_option("--prediction-steps")->check(aida::cli_checks::IntegerIn(0, 1000));
  cmd->get_option("--prediction-weight")->check(aida::cli_checks::FiniteIn(0));
  cmd->get_option("--clip-norm")->check(aida::cli_checks::FiniteIn(0));
  cmd->get_option("--weight-decay")->check(aida::cli_checks::FiniteIn(0));
  cmd->get_option("--validation-fraction")->check(aida::cli_checks::FractionBelowOne());
  cmd->get_option("--validation-seed")->check(aida::cli_checks::Seed());
  // An option of one model given to another would be ignored without a word (a sweep's axis would then
  // train the same model several times): refused as a usage error, by the "AIDA:"/"IDM:" of its help.
  cmd->callback([cmd, a] {
    for (const CLI::Option* o : cmd->get_options()) {
      const std::string& help = o->get_description();
      const std::string owner = help.rfind("AIDA:", 0) == 0 ? "aida" : help.rfind("IDM:", 0) == 0 ? "idm" : "";
      if (o->count() > 0 && !owner.empty() && a->model != owner) {
        throw CLI::ValidationError(o->get_name(), fmt::format("applies to --model {} only, not {}", owner, a->model));
      }
    }
  });
  return [a] { return RunTrain(*a); };
}

}  // namespace aida::cli
