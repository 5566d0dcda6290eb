#include "evaluation/offline.h"

#include <cmath>

namespace aida::evaluation {

OfflineEpisodeResult EvaluateOfflineEpisode(models::DriverAgent& agent, const training::TrainingEpisode& episode,
                                            int samples_per_step, std::mt19937_64& rng) {
  OfflineEpisodeResult result;
  result.dataset_episode = episode.dataset_episode;
  const int T = episode.num_steps();
  result.predicted_mean_mps2.resize(T);
  result.predicted_sd_mps2.resize(T);
  agent.Reset();
  double total = 0;
  for (int t = 0; t < T; ++t) {
    const auto f = episode.features.row(t);
    agent.Observe({f[0], f[1], f[2], f[3]});
    const double u = episode.accel_mps2[t];
    // Welford's running mean and sum of squared deviations (exactly 0 for a deterministic rule).
    double abs_error = 0, mean = 0, m2 = 0;
    for (int k = 0; k < samples_per_step; ++k) {
      const double u_hat = agent.SampleAcceleration(rng);
      abs_error += std::abs(u_hat - u);
      const double delta = u_hat - mean;
      mean += delta / (k + 1);
      m2 += delta * (u_hat - mean);
    }
    result.predicted_mean_mps2[t] = mean;
    result.predicted_sd_mps2[t] = std::sqrt(m2 / samples_per_step);
    total += abs_error / samples_per_step;
    agent.SetTakenAction(episode.actions[t]);
  }
  result.mae_mps2 = T > 0 ? total / T : 0.0;
  return result;
}

}  // namespace aida::evaluation
