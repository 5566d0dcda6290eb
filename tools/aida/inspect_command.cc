// `aida inspect`: interpretability exports of a trained AIDA model (paper Sec. V-D), for the report to plot:
//   observation_samples.csv  200 samples of O(o|s) per state, physical units, with the policy's action,
//                            the state and log P~(o)
//   beliefs.csv              per test episode and step: observation, recorded action, b_t(s), pi(a|b_t)
//                            (the belief conditioned on the recorded actions, as in offline evaluation)
//   model_summary.json       preferences, prior, state means and entropies, the preferred observation
//                            argmax P~(o), and each episode's action log-likelihood
#include <fmt/core.h>

#include <filesystem>
#include <random>
#include <sstream>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_file.h"
#include "model_io/model_file.h"
#include "models/aida_inspection.h"
#include "models/aida_objective.h"
#include "training/aida_trainer.h"
#include "common/cli_checks.h"

namespace aida::cli {
namespace {

namespace fs = std::filesystem;

struct InspectArgs {
  std::string model, data, out, group;
  int samples = 200;
  std::uint64_t seed = 0;
};

// z-scored observation -> physical (gap_m, rel_speed_mps, tau_inv_per_s).
Eigen::VectorXd Physical(const model_io::Normalisation& n, const Eigen::VectorXd& z) {
  Eigen::VectorXd o(z.size());
  for (Eigen::Index k = 0; k < z.size(); ++k) o[k] = z[k] * n.sd[k] + n.mean[k];
  return o;
}

int RunInspect(const InspectArgs& a) {
  RequireWritableDirectory(a.out, "--out");
  const model_io::ModelFile model = model_io::ReadModelFile(a.model);
  if (model.model_type != "aida") {
    throw InputError({a.model, 0, "model_type"}, "inspect needs an AIDA model, this is '" + model.model_type + "'");
  }
  const preprocess::Dataset dataset = preprocess::ReadDataset(a.data);
  const auto& d = model.discretisation;
  const models::AidaLayout layout = model_io::AidaLayoutOf(model.hyperparameters, static_cast<int>(d.mixture.num_components()), a.model);
  models::AidaPlan plan;
  models::ComputePlan(layout, model.parameters.data(), plan);
  fs::create_directories(a.out);

  // Observation samples.
  std::mt19937_64 rng(a.seed);
  const auto samples = models::SampleObservations(layout, plan, a.samples, rng);
  std::ostringstream csv;
  csv << "state,gap_m,rel_speed_mps,tau_inv_per_s,action,action_accel_mps2,log_preference\n";
  for (const auto& s : samples) {
    const Eigen::VectorXd o = Physical(d.normalisation, s.observation);
    csv << fmt::format("{},{:.6g},{:.6g},{:.6g},{},{:.6g},{:.6g}\n", s.state, o[0], o[1], o[2], s.action,
                       d.mixture.means[s.action], s.log_preference);
  }
  WriteFileAtomically(fs::path(a.out) / "observation_samples.csv", [&](std::ostream& os) { os << csv.str(); });

  // Beliefs and policies on the test episodes.
  std::vector<const preprocess::Episode*> test;
  for (const auto& e : dataset.episodes) {
    if (e.split == preprocess::Split::kTest && (a.group.empty() || e.group == a.group)) test.push_back(&e);
  }
  const auto data = training::MakeTrainingEpisodes(test, d);
  const auto sequences = training::AidaSequences(data, d.normalisation);
  std::vector<int> all(sequences.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const models::AidaBatch batch = models::MakeAidaBatch(sequences, all, layout.num_actions);
  models::AidaObjective objective(layout, {1.0});
  objective.Evaluate(model.parameters, batch, nullptr);
  std::ostringstream beliefs;
  beliefs << "episode,group,t,gap_m,rel_speed_mps,tau_inv_per_s,speed_mps,action,accel_mps2,map_state";
  for (int s = 0; s < layout.num_states; ++s) beliefs << ",b" << s;
  for (int k = 0; k < layout.num_actions; ++k) beliefs << ",pi" << k;
  beliefs << "\n";
  nlohmann::json episodes = nlohmann::json::array();
  for (std::size_t slot = 0; slot < batch.episodes.size(); ++slot) {
    const int e = batch.episodes[slot];
    const training::TrainingEpisode& ep = data[e];
    double log_likelihood = 0;
    for (int t = 0; t < ep.num_steps(); ++t) {
      const Eigen::Index column = batch.offsets[t] + static_cast<Eigen::Index>(slot);
      const auto b = objective.beliefs().col(column);
      const auto log_pi = objective.log_policies().col(column);
      Eigen::Index map_state = 0;
      b.maxCoeff(&map_state);
      log_likelihood += log_pi[ep.actions[t]];
      beliefs << fmt::format("{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{},{:.6g},{}", ep.dataset_episode, test[e]->group, t,
                             ep.features(t, 0), ep.features(t, 1), ep.features(t, 2), ep.features(t, 3), ep.actions[t],
                             ep.accel_mps2[t], map_state);
      for (int s = 0; s < layout.num_states; ++s) beliefs << fmt::format(",{:.5g}", b[s]);
      for (int k = 0; k < layout.num_actions; ++k) beliefs << fmt::format(",{:.5g}", std::exp(log_pi[k]));
      beliefs << "\n";
    }
    episodes.push_back({{"episode", ep.dataset_episode}, {"group", test[e]->group}, {"steps", ep.num_steps()},
                        {"action_log_likelihood_per_step", log_likelihood / std::max(1, ep.num_steps())}});
  }
  WriteFileAtomically(fs::path(a.out) / "beliefs.csv", [&](std::ostream& os) { os << beliefs.str(); });

  const Eigen::VectorXd preferred = Physical(d.normalisation, models::PreferredObservation(layout, plan));
  nlohmann::json states = nlohmann::json::array();
  for (int s = 0; s < layout.num_states; ++s) {
    const Eigen::VectorXd mean = Physical(d.normalisation, models::InverseFlow(layout, plan, plan.means.col(s)));
    states.push_back({{"state", s}, {"preference", std::exp(plan.log_preference[s])}, {"prior", plan.initial[s]},
                      {"mean_observation", {mean[0], mean[1], mean[2]}}, {"base_entropy_nats", plan.entropy[s]}});
  }
  const nlohmann::json summary = {{"model", a.model}, {"feature_names", {"gap_m", "rel_speed_mps", "tau_inv_per_s"}},
                                  {"num_states", layout.num_states}, {"num_actions", layout.num_actions},
                                  {"action_means_mps2", std::vector<double>(d.mixture.means.data(), d.mixture.means.data() + d.mixture.means.size())},
                                  {"preferred_observation", {preferred[0], preferred[1], preferred[2]}},
                                  {"states", states}, {"test_episodes", episodes}};
  WriteJsonFile(fs::path(a.out) / "model_summary.json", summary, 1);
  fmt::print("aida inspect: {} states, {} samples, {} test episodes ({} steps)\n", layout.num_states, samples.size(),
             sequences.size(), batch.num_columns());
  fmt::print("  preferred observation argmax P~(o): gap {:.2f} m, rel. speed {:.3f} m/s, 1/TTC {:.4f} 1/s\n", preferred[0],
             preferred[1], preferred[2]);
  fmt::print("  -> {}/{{observation_samples.csv, beliefs.csv, model_summary.json}}\n", a.out);
  return kExitOk;
}

}  // namespace

CommandRunner RegisterInspect(CLI::App& app) {
  auto a = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand("inspect", "interpretability exports of a trained AIDA model (CSV/JSON)");
  cmd->add_option("--model", a->model, "AIDA model file")->required();
  cmd->add_option("--data", a->data, "dataset whose test episodes are replayed")->required();
  cmd->add_option("--out,-o", a->out, "output directory")->required();
  cmd->add_option("--group", a->group, "only test episodes of this lane group (default: all)");
  cmd->add_option("--samples", a->samples, "observation samples per state")->capture_default_str();
  cmd->add_option("--seed", a->seed, "seed of the observation samples")->capture_default_str();
  cmd->get_option("--samples")->check(aida::cli_checks::IntegerIn(1, 100000));
  cmd->get_option("--seed")->check(aida::cli_checks::Seed());
  return [a] { return RunInspect(*a); };
}

}  // namespace aida::cli
