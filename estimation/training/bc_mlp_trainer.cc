#include "training/bc_mlp_trainer.h"
#include "core/random.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>

#include <fmt/core.h>

#include "core/error.h"
#include "core/interrupt.h"
#include "core/progress.h"
#include "models/softmax_loss.h"

namespace aida::training {

std::vector<Eigen::MatrixXd> BcInputs(const std::vector<TrainingEpisode>& data, const Normalisation& n) {
  std::vector<Eigen::MatrixXd> inputs;
  for (const TrainingEpisode& e : data) {
    Eigen::MatrixXd x(e.num_steps(), kNumBcFeatures);
    for (int k = 0; k < kNumBcFeatures; ++k) {
      x.col(k) = (e.features.col(k).array() - n.mean[k]) / n.sd[k];
    }
    inputs.push_back(std::move(x));
  }
  return inputs;
}

double BcMlpLoss(const models::MlpLayout& layout, const Eigen::VectorXd& theta, const std::vector<Eigen::MatrixXd>& inputs,
                 const std::vector<TrainingEpisode>& data, const std::vector<int>& episodes, Eigen::VectorXd* gradient,
                 BcMlpWorkspace& ws) {
  Eigen::Index rows = 0;
  for (int e : episodes) rows += inputs[e].rows();
  ws.x.resize(rows, kNumBcFeatures);
  ws.actions.clear();
  Eigen::Index r = 0;
  for (int e : episodes) {
    ws.x.middleRows(r, inputs[e].rows()) = inputs[e].cast<float>();
    r += inputs[e].rows();
    ws.actions.insert(ws.actions.end(), data[e].actions.begin(), data[e].actions.end());
  }
  ws.weights.assign(rows, 1.0);
  ws.theta = theta.cast<float>();
  models::MlpForward(layout, ws.theta.data(), ws.x, ws.logits, &ws.activations);
  const double loss = models::SoftmaxNllWithGradient(ws.logits, ws.actions, ws.weights, static_cast<double>(rows), ws.logits_gradient);
  if (!gradient) return loss;
  ws.gradient.setZero(theta.size());
  models::MlpBackward(layout, ws.theta.data(), ws.activations, ws.logits_gradient, ws.gradient.data());
  *gradient = ws.gradient.cast<double>();
  return loss;
}

TrainResult TrainModel(const std::string& label, Eigen::VectorXd initial, const EpisodeLoss& loss,
                       const std::function<int(int)>& steps_of, int num_episodes, const TrainOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<int>& validation = options.validation;
  std::vector<int> train;
  for (int e = 0, v = 0; e < num_episodes; ++e) {
    while (v < static_cast<int>(validation.size()) && validation[v] < e) ++v;
    if (v == static_cast<int>(validation.size()) || validation[v] != e) train.push_back(e);
  }
  AIDA_ASSERT(std::is_sorted(validation.begin(), validation.end()), "validation episodes sorted");
  TrainResult result;
  result.num_train_episodes = static_cast<int>(train.size());
  result.num_validation_episodes = static_cast<int>(validation.size());
  result.parameters = std::move(initial);
  AdamW adam(result.parameters.size(), options.adam);
  std::mt19937_64 rng(options.seed + 2);
  Eigen::VectorXd gradient(result.parameters.size());
  Progress progress(label, options.epochs, "epochs", options.progress);
  for (int epoch = 0; epoch < options.epochs; ++epoch) {
    SeededShuffle(train, rng);
    double epoch_loss = 0;
    long epoch_steps = 0;
    for (std::size_t b = 0; b < train.size(); b += options.batch_episodes) {
      ThrowIfInterrupted();
      const std::vector<int> batch(train.begin() + b, train.begin() + std::min(train.size(), b + options.batch_episodes));
      long steps = 0;
      for (int e : batch) steps += steps_of(e);
      const double batch_loss = loss(result.parameters, batch, &gradient);
      // A diverged run is refused here, before its parameters could be written as a model.
      if (!std::isfinite(batch_loss) || !gradient.allFinite()) {
        throw InputError({label, 0, "learning rate"}, fmt::format("training diverged in epoch {} (loss {}, gradient {}); lower --lr",
                                                                 epoch + 1, batch_loss, gradient.allFinite() ? "finite" : "not finite"));
      }
      epoch_loss += steps * batch_loss;
      epoch_steps += steps;
      adam.Step(result.parameters, gradient);
    }
    if (!result.parameters.allFinite()) {
      throw InputError({label, 0, "learning rate"}, fmt::format("training diverged in epoch {} (parameters not finite); lower --lr", epoch + 1));
    }
    result.train_loss.push_back(epoch_loss / std::max(1L, epoch_steps));
    if (!validation.empty()) result.validation_loss.push_back(loss(result.parameters, validation, nullptr));
    progress.Update(epoch + 1, "train NLL " + std::to_string(result.train_loss.back()).substr(0, 6) +
                                   (validation.empty() ? "" : ", validation NLL " + std::to_string(result.validation_loss.back()).substr(0, 6)));
  }
  progress.Finish();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

TrainResult TrainBcMlp(const models::MlpLayout& layout, const std::vector<TrainingEpisode>& data,
                       const Normalisation& normalisation, const TrainOptions& options) {
  const std::vector<Eigen::MatrixXd> inputs = BcInputs(data, normalisation);
  BcMlpWorkspace workspace;
  return TrainModel(
      "train bc-mlp", models::InitialiseMlp(layout, options.seed + 1),
      [&](const Eigen::VectorXd& theta, const std::vector<int>& episodes, Eigen::VectorXd* gradient) {
        return BcMlpLoss(layout, theta, inputs, data, episodes, gradient, workspace);
      },
      [&](int e) { return data[e].num_steps(); }, static_cast<int>(data.size()), options);
}

models::SequenceBatch MakeSequenceBatch(const std::vector<Eigen::MatrixXd>& inputs, const std::vector<TrainingEpisode>& data,
                                        const std::vector<int>& episodes) {
  // Longest first, so the episodes still running at step t are the first n_t rows (no padded work).
  std::vector<int> rows = episodes;
  std::stable_sort(rows.begin(), rows.end(), [&](int a, int b) { return data[a].num_steps() > data[b].num_steps(); });
  models::SequenceBatch batch;
  const int longest = rows.empty() ? 0 : data[rows.front()].num_steps();
  Eigen::Index live = static_cast<Eigen::Index>(rows.size());
  for (int t = 0; t < longest; ++t) {
    while (live > 0 && data[rows[live - 1]].num_steps() <= t) --live;
    models::MatrixX<double> x(live, kNumBcFeatures);
    std::vector<int> actions(live);
    for (Eigen::Index b = 0; b < live; ++b) {
      x.row(b) = inputs[rows[b]].row(t);
      actions[b] = data[rows[b]].actions[t];
    }
    batch.live_steps += static_cast<double>(live);
    batch.inputs.push_back(std::move(x));
    batch.masks.push_back(Eigen::VectorXd::Ones(live));
    batch.actions.push_back(std::move(actions));
  }
  return batch;
}

TrainResult TrainBcRnn(const models::BcRnnLayout& layout, const std::vector<TrainingEpisode>& data,
                       const Normalisation& normalisation, const TrainOptions& options) {
  const std::vector<Eigen::MatrixXd> inputs = BcInputs(data, normalisation);
  Eigen::VectorXd initial(layout.num_parameters());
  initial << models::InitialiseGru(layout.gru, options.seed + 1), models::InitialiseMlp(layout.head, options.seed + 3);
  return TrainModel(
      "train bc-rnn", std::move(initial),
      [&](const Eigen::VectorXd& theta, const std::vector<int>& episodes, Eigen::VectorXd* gradient) {
        const models::SequenceBatch batch = MakeSequenceBatch(inputs, data, episodes);
        if (gradient) return models::BcRnnLossAndGradient(layout, theta.data(), batch, gradient->data(), models::Precision::kFloat);
        return models::BcRnnLoss<double>(layout, theta.data(), batch);
      },
      [&](int e) { return data[e].num_steps(); }, static_cast<int>(data.size()), options);
}

}  // namespace aida::training
