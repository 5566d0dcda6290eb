// Training loop and behaviour cloning (paper Sec. V-A, DESIGN.md sec. 4). BC-MLP: z-scored (d, dv, tau_inv) -> 40 -> 40 ->
// 40 -> K logits, trained by maximum likelihood of the discrete actions with AdamW on mini-batches of
// episodes; the loss is the mean NLL per step.
#pragma once

#include <Eigen/Core>
#include <vector>

#include <functional>
#include <string>

#include "models/bc_rnn.h"
#include "models/mlp.h"
#include "training/adam.h"
#include "training/training_data.h"

namespace aida::training {

struct TrainOptions {
  int epochs = 500;
  int batch_episodes = 100;
  std::vector<int> validation;  // episodes held out of training for a validation curve (none: the paper's protocol)
  AdamOptions adam;
  std::uint64_t seed = 0;
  bool progress = true;
};

struct TrainResult {
  Eigen::VectorXd parameters;
  std::vector<double> train_loss, validation_loss;  // per epoch: mean NLL per step (validation: empty without a hold-out)
  double wall_s = 0;
  int num_train_episodes = 0, num_validation_episodes = 0;
};

// Buffers of BcMlpLoss kept between mini-batches, so a training run does not allocate (and fault in) fresh
// batch-sized matrices at every step. BC-MLP computes in float32, as the authors' PyTorch code does; the
// optimiser state and the model file stay double.
struct BcMlpWorkspace {
  models::MatrixX<float> x, logits, logits_gradient;
  std::vector<models::MatrixX<float>> activations;
  Eigen::VectorXf theta, gradient;
  std::vector<int> actions;
  std::vector<double> weights;
};

// Mean NLL per step of `episodes` (indices into `data`) and, when `gradient` is non-null, its gradient
// (float32 arithmetic, see BcMlpWorkspace).
double BcMlpLoss(const models::MlpLayout& layout, const Eigen::VectorXd& theta, const std::vector<Eigen::MatrixXd>& inputs,
                 const std::vector<TrainingEpisode>& data, const std::vector<int>& episodes, Eigen::VectorXd* gradient,
                 BcMlpWorkspace& workspace);

// z-scored BC inputs (d, dv, tau_inv) of each episode.
std::vector<Eigen::MatrixXd> BcInputs(const std::vector<TrainingEpisode>& data, const Normalisation& n);

// Loss (mean NLL per step) of a set of episodes; writes the gradient when `gradient` is non-null.
using EpisodeLoss = std::function<double(const Eigen::VectorXd& theta, const std::vector<int>& episodes, Eigen::VectorXd* gradient)>;

// The shared training loop: every episode not in options.validation is trained on; seeded shuffles, mini-batches of episodes, AdamW with
// clipping, per-epoch train and validation loss, progress with loss and ETA. `steps_of(e)` weights the
// epoch mean by episode length.
TrainResult TrainModel(const std::string& label, Eigen::VectorXd initial, const EpisodeLoss& loss,
                       const std::function<int(int)>& steps_of, int num_episodes, const TrainOptions& options);

TrainResult TrainBcMlp(const models::MlpLayout& layout, const std::vector<TrainingEpisode>& data,
                       const Normalisation& normalisation, const TrainOptions& options);

// BC-RNN: GRU over whole episodes, batched with padding and masks.
TrainResult TrainBcRnn(const models::BcRnnLayout& layout, const std::vector<TrainingEpisode>& data,
                       const Normalisation& normalisation, const TrainOptions& options);

// Padded, time-major batch of the given episodes' z-scored inputs and actions.
models::SequenceBatch MakeSequenceBatch(const std::vector<Eigen::MatrixXd>& inputs, const std::vector<TrainingEpisode>& data,
                                        const std::vector<int>& episodes);

}  // namespace aida::training
