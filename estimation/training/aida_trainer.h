// Training of the active inference driving agent by bi-level MAP estimation (paper Algorithm 1, DESIGN.md
// sec. 4): the shared training loop (bc_mlp_trainer.h) on the loss -J / (number of steps), J the objective
// of models/aida_objective.h, with a data-driven initialisation.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "models/aida_layout.h"
#include "models/aida_reference.h"
#include "training/bc_mlp_trainer.h"
#include "training/training_data.h"

namespace aida::training {

// The default weight lambda of the observation likelihood (paper Eq. (formulation): "for some lambda > 0").
// Rule: the authors' reference code (ran-weii/interactive_inference) weights the one-step observation term by
// 0.2, so we take 0.2 without looking at any of our data; `aida paper --lambda-sweep` reports the trade-off.
// That code also adds a 5-step observation-prediction term, weight 0.2: an option here
// (`--prediction-steps 5 --prediction-weight 0.2`, the paper variant aida-pred5), off by default because the
// paper's objective has no such term.
inline constexpr double kDefaultLambda = 0.2;

struct AidaTrainOptions {
  models::AidaLayout layout;
  models::AidaObjectiveWeights weights{kDefaultLambda, 0, 0};  // of the observation and prediction terms
  double flow_learning_rate = 1e-3;   // the paper's smaller rate for the flow network
  TrainOptions train;                 // defaults set by DefaultAidaTrainOptions
};

// The paper's defaults: 500 epochs, batch 100, learning rate 0.01.
AidaTrainOptions DefaultAidaTrainOptions();

// z-scored (gap, rel_speed, tau_inv) observations and discrete actions of each episode.
std::vector<models::AidaSequence> AidaSequences(const std::vector<TrainingEpisode>& data, const Normalisation& n);

// Initial parameters: state means by seeded k-means++ and Lloyd iterations on (a subsample of) the
// observations, each state's Cholesky factor from its cluster's spread (diagonal), near-uniform transition
// and preference logits (small seeded noise to break the symmetry between states), a uniform prior, and a
// flow that starts at the identity (last layer zero).
Eigen::VectorXd InitialiseAida(const models::AidaLayout& layout, const std::vector<models::AidaSequence>& sequences,
                               std::uint64_t seed);

struct AidaTrainResult {
  TrainResult train;
  // On the training episodes; the prediction NLL is per predicted step (0 when the term is off).
  double final_policy_nll_per_step = 0, final_observation_nll_per_step = 0, final_prediction_nll_per_step = 0;
};

AidaTrainResult TrainAida(const std::vector<models::AidaSequence>& sequences, const AidaTrainOptions& options);

}  // namespace aida::training
