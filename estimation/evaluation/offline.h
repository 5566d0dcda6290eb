// Offline evaluation (paper Sec. V-C "Offline Evaluation", DESIGN.md sec. 5): a model predicts each recorded
// step of a test episode from the recorded history.
//   Per step t: the agent observes o_t; 30 actions are drawn from pi(.|history) and mapped to their component
//   means (IDM: its deterministic rule); MAE_t = mean_k |u_hat_k - u_t|. The agent is then told the recorded
//   action a_t (SetTakenAction), so a belief-filtering agent conditions on what the driver actually did.
//   Episode MAE = mean_t MAE_t; the summary over episodes is the IQM.
#pragma once

#include <random>
#include <vector>

#include "models/agent.h"
#include "training/training_data.h"

namespace aida::evaluation {

struct OfflineEpisodeResult {
  int dataset_episode = 0;
  double mae_mps2 = 0;                      // mean over steps of MAE_t
  std::vector<double> predicted_mean_mps2;  // per step: mean of the sampled accelerations
  std::vector<double> predicted_sd_mps2;    // per step: their standard deviation (population)
};

// Runs `agent` (Reset first) over `episode`, drawing `samples_per_step` actions per step from `rng`.
OfflineEpisodeResult EvaluateOfflineEpisode(models::DriverAgent& agent, const training::TrainingEpisode& episode,
                                            int samples_per_step, std::mt19937_64& rng);

}  // namespace aida::evaluation
