#include "training/aida_trainer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "core/random.h"
#include "models/aida_objective.h"

namespace aida::training {

using models::CovarianceType;

AidaTrainOptions DefaultAidaTrainOptions() {
  AidaTrainOptions o;
  o.train.epochs = 500;
  o.train.batch_episodes = 100;
  o.train.adam.learning_rate = 0.01;
  return o;
}

std::vector<models::AidaSequence> AidaSequences(const std::vector<TrainingEpisode>& data, const Normalisation& n) {
  std::vector<models::AidaSequence> sequences;
  sequences.reserve(data.size());
  for (const TrainingEpisode& e : data) {
    models::AidaSequence s;
    s.observations.resize(kNumBcFeatures, e.num_steps());
    for (int k = 0; k < kNumBcFeatures; ++k) {
      s.observations.row(k) = ((e.features.col(k).array() - n.mean[k]) / n.sd[k]).matrix().transpose();
    }
    s.actions = e.actions;
    sequences.push_back(std::move(s));
  }
  return sequences;
}

namespace {

// Seeded k-means++ seeding and Lloyd iterations (columns of `x` are points). Returns the centres (D x k)
// and writes each point's cluster.
Eigen::MatrixXd KMeans(const Eigen::MatrixXd& x, int k, std::mt19937_64& rng, std::vector<int>& assignment) {
  const Eigen::Index n = x.cols();
  Eigen::MatrixXd centres(x.rows(), k);
  centres.col(0) = x.col(static_cast<Eigen::Index>(rng() % n));
  Eigen::VectorXd d2 = (x.colwise() - centres.col(0)).colwise().squaredNorm().transpose();
  for (int c = 1; c < k; ++c) {
    double target = Uniform01(rng) * d2.sum();
    Eigen::Index pick = n - 1;
    for (Eigen::Index i = 0; i < n; ++i) {
      target -= d2[i];
      if (target <= 0) {
        pick = i;
        break;
      }
    }
    centres.col(c) = x.col(pick);
    d2 = d2.cwiseMin((x.colwise() - centres.col(c)).colwise().squaredNorm().transpose());
  }
  assignment.assign(n, 0);
  for (int iteration = 0; iteration < 20; ++iteration) {
    for (Eigen::Index i = 0; i < n; ++i) (centres.colwise() - x.col(i)).colwise().squaredNorm().minCoeff(&assignment[i]);
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(x.rows(), k);
    Eigen::VectorXd count = Eigen::VectorXd::Zero(k);
    for (Eigen::Index i = 0; i < n; ++i) {
      sum.col(assignment[i]) += x.col(i);
      count[assignment[i]] += 1;
    }
    for (int c = 0; c < k; ++c) {
      if (count[c] > 0) centres.col(c) = sum.col(c) / count[c];
    }
  }
  return centres;
}

}  // namespace

Eigen::VectorXd InitialiseAida(const models::AidaLayout& layout, const std::vector<models::AidaSequence>& sequences,
                               std::uint64_t seed) {
  const int S = layout.num_states, D = layout.obs_dim;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 0.1);
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(layout.num_parameters());
  for (Eigen::Index k = 0; k < layout.initial_offset(); ++k) theta[k] = normal(rng);  // transitions, preferences

  // A seeded subsample of at most 20,000 observations.
  Eigen::Index total = 0;
  for (const auto& s : sequences) total += s.num_steps();
  const Eigen::Index n = std::min<Eigen::Index>(total, 20000);
  Eigen::MatrixXd x(D, n);
  const double keep = static_cast<double>(n) / static_cast<double>(std::max<Eigen::Index>(total, 1));
  Eigen::Index filled = 0;
  for (const auto& s : sequences) {
    for (int t = 0; t < s.num_steps() && filled < n; ++t) {
      if (Uniform01(rng) < keep) x.col(filled++) = s.observations.col(t);
    }
  }
  x.conservativeResize(D, filled);
  std::vector<int> assignment;
  const Eigen::MatrixXd centres = KMeans(x, S, rng, assignment);
  Eigen::Map<Eigen::MatrixXd>(theta.data() + layout.mean_offset(), D, S) = centres;

  // Log standard deviations per cluster (tied: of all points), floored so that a tight cluster does not
  // start as a spike.
  Eigen::MatrixXd sq = Eigen::MatrixXd::Zero(D, S);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(S);
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    sq.col(assignment[i]) += (x.col(i) - centres.col(assignment[i])).cwiseAbs2();
    count[assignment[i]] += 1;
  }
  for (int b = 0; b < layout.num_cholesky_blocks(); ++b) {
    Eigen::VectorXd var = layout.covariance == CovarianceType::kTied ? Eigen::VectorXd(sq.rowwise().sum() / std::max(1.0, count.sum()))
                                                                     : Eigen::VectorXd(sq.col(b) / std::max(1.0, count[b]));
    for (int i = 0; i < D; ++i) {
      theta[layout.cholesky_offset() + static_cast<Eigen::Index>(b) * layout.cholesky_block_size() + i] =
          0.5 * std::log(std::clamp(var[i], 0.05 * 0.05, 1.0));
    }
  }
  if (layout.has_flow()) {
    const models::MlpLayout flow = layout.flow_layout();
    Eigen::VectorXd f = models::InitialiseMlp(flow, seed + 7);
    f.segment(flow.weight_offset(2), flow.num_parameters() - flow.weight_offset(2)).setZero();  // identity flow
    theta.tail(layout.num_flow()) = f;
  }
  return theta;
}

AidaTrainResult TrainAida(const std::vector<models::AidaSequence>& sequences, const AidaTrainOptions& options) {
  const models::AidaLayout& layout = options.layout;
  TrainOptions train = options.train;
  if (layout.has_flow()) {
    train.adam.learning_rate_scale = Eigen::VectorXd::Ones(layout.num_parameters());
    train.adam.learning_rate_scale.tail(layout.num_flow()).setConstant(options.flow_learning_rate / train.adam.learning_rate);
  }
  models::AidaObjective objective(layout, options.weights, models::Precision::kFloat);
  const auto loss = [&](const Eigen::VectorXd& theta, const std::vector<int>& episodes, Eigen::VectorXd* gradient) {
    const models::AidaBatch batch = models::MakeAidaBatch(sequences, episodes, layout.num_actions);
    if (gradient) gradient->setZero(theta.size());
    const models::AidaObjectiveValue v = objective.Evaluate(theta, batch, gradient);
    const double scale = -1.0 / static_cast<double>(std::max<Eigen::Index>(1, v.num_steps));
    if (gradient) *gradient *= scale;
    return scale * v.objective(options.weights);
  };
  AidaTrainResult result;
  result.train = TrainModel("train aida", InitialiseAida(layout, sequences, train.seed + 1), loss,
                            [&](int e) { return sequences[e].num_steps(); }, static_cast<int>(sequences.size()), train);
  std::vector<int> all(sequences.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const models::AidaObjectiveValue v = objective.Evaluate(result.train.parameters, models::MakeAidaBatch(sequences, all, layout.num_actions), nullptr);
  result.final_policy_nll_per_step = -v.policy_log_likelihood / std::max<Eigen::Index>(1, v.num_steps);
  result.final_observation_nll_per_step = -v.observation_log_likelihood / std::max<Eigen::Index>(1, v.num_steps);
  if (options.weights.has_prediction()) {
    Eigen::Index predicted = 0;
    for (const models::AidaSequence& s : sequences) predicted += std::max(0, s.num_steps() - options.weights.prediction_steps);
    result.final_prediction_nll_per_step = -v.prediction_log_likelihood / static_cast<double>(std::max<Eigen::Index>(1, predicted));
  }
  return result;
}

}  // namespace aida::training
