#include "models/aida_objective.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "models/small_product.h"

namespace aida::models {

namespace {

// The filter's forward recursion over a batch (see the header): b_t = e_t * p_t / z_t with the scaled
// likelihoods e_t already in `scaled`, which become e_t / z_t; z_t goes to `normaliser`.
template <int S>
void FilterRecursion(const AidaBatch& batch, const std::vector<Eigen::MatrixXd>& transition_t, const Eigen::VectorXd& initial,
                     Eigen::MatrixXd& belief, Eigen::MatrixXd& scaled, Eigen::RowVectorXd& normaliser) {
  using Vector = Eigen::Matrix<double, S, 1>;
  const Eigen::Index n = belief.rows();
  for (int t = 0; t < batch.num_times(); ++t) {
    const Eigen::Index begin = batch.offsets[t], live = batch.num_live(t);
    for (Eigen::Index i = 0; i < live; ++i) {
      const Eigen::Index j = begin + i;
      Eigen::Map<Vector> b(belief.col(j).data(), n), e(scaled.col(j).data(), n);
      if (t == 0) {
        b = initial;
      } else {
        const Eigen::Index jp = batch.offsets[t - 1] + i;
        SquareProduct<S, false>(transition_t[batch.actions[jp]].data(), belief.col(jp).data(), b.data(), n);
      }
      b.array() *= e.array();
      const double z = b.sum();
      b /= z;
      e /= z;
      normaliser[j] = z;
    }
  }
}

// The recursion's adjoint for t >= 1 (see the header), backwards in time: belief_bar becomes
// bbar - <bbar, b_t> + lambda, scaled becomes dJ/dp_t, and dJ/db_{t-1} += T[a_{t-1}] dJ/dp_t.
template <int S>
void FilterAdjoint(const AidaBatch& batch, const std::vector<Eigen::MatrixXd>& transition, double lambda, const Eigen::MatrixXd& belief,
                   Eigen::MatrixXd& belief_bar, Eigen::MatrixXd& scaled) {
  using Vector = Eigen::Matrix<double, S, 1>;
  const Eigen::Index n = belief.rows();
  for (int t = batch.num_times() - 1; t >= 1; --t) {
    const Eigen::Index begin = batch.offsets[t], live = batch.num_live(t);
    for (Eigen::Index i = 0; i < live; ++i) {
      const Eigen::Index j = begin + i, jp = batch.offsets[t - 1] + i;
      Eigen::Map<Vector> b_bar(belief_bar.col(j).data(), n), p_bar(scaled.col(j).data(), n);
      b_bar.array() += lambda - b_bar.dot(Eigen::Map<const Vector>(belief.col(j).data(), n));
      p_bar = b_bar.cwiseProduct(p_bar);
      SquareProduct<S, true>(transition[batch.actions[jp]].data(), p_bar.data(), belief_bar.col(jp).data(), n);
    }
  }
}

}  // namespace

AidaBatch MakeAidaBatch(const std::vector<AidaSequence>& sequences, const std::vector<int>& indices, int num_actions) {
  AidaBatch batch;
  batch.episodes = indices;
  std::stable_sort(batch.episodes.begin(), batch.episodes.end(),
                   [&](int a, int b) { return sequences[a].num_steps() > sequences[b].num_steps(); });
  const int longest = batch.episodes.empty() ? 0 : sequences[batch.episodes.front()].num_steps();
  const Eigen::Index D = batch.episodes.empty() ? 0 : sequences[batch.episodes.front()].observations.rows();
  Eigen::Index columns = 0;
  for (int e : batch.episodes) columns += sequences[e].num_steps();
  batch.observations.resize(D, columns);
  batch.actions.resize(columns);
  batch.offsets.assign(1, 0);
  batch.after_action.assign(num_actions, {});
  batch.before_action.assign(num_actions, {});
  Eigen::Index c = 0;
  for (int t = 0; t < longest; ++t) {
    for (std::size_t i = 0; i < batch.episodes.size(); ++i) {
      const AidaSequence& e = sequences[batch.episodes[i]];
      if (t >= e.num_steps()) break;  // sorted: the rest are shorter
      batch.observations.col(c) = e.observations.col(t);
      batch.actions[c] = e.actions[t];
      AIDA_ASSERT(e.actions[t] >= 0 && e.actions[t] < num_actions, "action index out of range");
      if (t > 0) {
        const int previous = e.actions[t - 1];
        batch.after_action[previous].push_back(c);
        batch.before_action[previous].push_back(batch.offsets[t - 1] + static_cast<Eigen::Index>(i));
      }
      ++c;
    }
    batch.offsets.push_back(c);
  }
  return batch;
}

AidaObjective::AidaObjective(AidaLayout layout, AidaObjectiveWeights weights, Precision flow_precision)
    : layout_(layout), weights_(weights), flow_precision_(flow_precision) {
  AIDA_ASSERT(weights.prediction_steps >= 0 && std::isfinite(weights.lambda) && std::isfinite(weights.prediction_weight),
              "objective weights");
}

void AidaObjective::Reserve(Eigen::Index columns) {
  columns_ = columns;
  if (belief_.cols() >= columns) return;
  const Eigen::Index S = layout_.num_states, A = layout_.num_actions, D = layout_.obs_dim;
  const Eigen::Index F = NumQuadraticFeatures(layout_.obs_dim);
  x_.resize(D, columns);
  phi_.resize(F, columns);
  loglik_.resize(S, columns);
  scaled_.resize(S, columns);
  belief_.resize(S, columns);
  log_policy_.resize(A, columns);
  belief_bar_.resize(S, columns);
  work_.resize(std::max(F, 2 * D), columns);
  column_max_.resize(columns);
  normaliser_.resize(columns);
  policy_max_.resize(columns);
  policy_sum_.resize(columns);
  if (weights_.has_prediction()) {
    prediction_chain_.resize(S, weights_.prediction_steps + 1);
    prediction_l_bar_.resize(S, columns);
    prediction_next_bar_.resize(S);
  }
}

template <typename T>
void AidaObjective::NetworkForward(FlowNetwork<T>& net, const AidaBatch& batch) {
  net.weights = plan_.masked_flow.cast<T>();
  net.input = batch.observations.transpose().cast<T>();
  MlpForward<T>(layout_.flow_layout(), net.weights.data(), net.input, net.output, &net.activations);
  flow_out_ = net.output.template cast<double>();
}

template <typename T>
void AidaObjective::NetworkBackward(FlowNetwork<T>& net, double* gradient) {
  net.output_bar = flow_out_bar_.cast<T>();
  net.gradient.setZero(layout_.num_flow());
  MlpBackward<T>(layout_.flow_layout(), net.weights.data(), net.activations, net.output_bar, net.gradient.data());
  Eigen::Map<Eigen::VectorXd>(gradient + layout_.flow_offset(), layout_.num_flow()) +=
      net.gradient.template cast<double>().cwiseProduct(plan_.flow_mask);
}

void AidaObjective::FlowForward(const AidaBatch& batch) {
  const Eigen::Index N = columns_, D = layout_.obs_dim;
  if (flow_precision_ == Precision::kFloat) {
    NetworkForward(network_float_, batch);
  } else {
    NetworkForward(network_double_, batch);
  }
  // x_i = (o_i - m_i) exp(-alpha_i); log|det dx/do| = -sum_i alpha_i, added to every state's log-likelihood.
  // The exponential over contiguous columns (vectorised), kept for the backward pass.
  flow_scale_ = (-flow_out_.rightCols(D)).array().exp().matrix();
  x_.leftCols(N) = ((batch.observations - flow_out_.leftCols(D).transpose()).array() * flow_scale_.transpose().array()).matrix();
}

void AidaObjective::Forward(const AidaBatch& batch, AidaObjectiveValue& value) {
  const Eigen::Index N = columns_;
  if (layout_.has_flow()) {
    FlowForward(batch);
  } else {
    x_.leftCols(N) = batch.observations;
  }
  for (Eigen::Index j = 0; j < N; ++j) QuadraticFeatures(x_.col(j), phi_.col(j));
  loglik_.leftCols(N).noalias() = plan_.quadratic * phi_.leftCols(N);
  if (layout_.has_flow()) loglik_.leftCols(N).rowwise() -= flow_out_.rightCols(layout_.obs_dim).rowwise().sum().transpose();

  // exp(l_t - max l_t) depends on the data and the observation model only, so it is taken for the whole
  // batch at once, outside the sequential recursion; so is log sigma_t = max l_t + log z_t after it.
  // Column by column: Eigen vectorises the exponential of a column minus a scalar, not of a matrix minus a
  // broadcast row.
  for (Eigen::Index j = 0; j < N; ++j) {
    column_max_[j] = loglik_.col(j).maxCoeff();
    scaled_.col(j) = (loglik_.col(j).array() - column_max_[j]).exp().matrix();
  }
  WithStateCount(layout_.num_states, [&](auto s) {
    FilterRecursion<decltype(s)::value>(batch, plan_.transition_t, plan_.initial, belief_, scaled_, normaliser_);
  });
  const Eigen::Index first = batch.offsets[std::min(1, batch.num_times())];  // the columns of t >= 1
  const double observation_ll =
      (column_max_.segment(first, N - first).array() + normaliser_.segment(first, N - first).array().log()).sum();

  log_policy_.leftCols(N).noalias() = plan_.q1().transpose() * belief_.leftCols(N);
  // log pi(.|b_t) = Q - logsumexp Q, the logarithms of the whole batch in one vectorised pass.
  for (Eigen::Index j = 0; j < N; ++j) {
    const auto q = log_policy_.col(j);
    policy_max_[j] = q.maxCoeff();
    policy_sum_[j] = (q.array() - policy_max_[j]).exp().sum();
  }
  policy_max_.head(N).array() += policy_sum_.head(N).array().log();
  double policy_ll = 0;
  for (Eigen::Index j = 0; j < N; ++j) {
    log_policy_.col(j).array() -= policy_max_[j];
    policy_ll += log_policy_(batch.actions[j], j);
  }
  value.policy_log_likelihood = policy_ll;
  value.observation_log_likelihood = observation_ll;
  value.prediction_log_likelihood = weights_.has_prediction() ? PredictionForward(batch) : 0.0;
  value.num_steps = N;
}

void AidaObjective::PredictionChain(const AidaBatch& batch, int t, Eigen::Index i) {
  const int k = weights_.prediction_steps;
  prediction_chain_.col(0) = belief_.col(batch.offsets[t] + i);
  for (int m = 0; m < k; ++m) {
    SquareProduct<false>(plan_.transition_t[batch.actions[batch.offsets[t + m] + i]], prediction_chain_.col(m).data(), prediction_chain_.col(m + 1).data());
  }
}

double AidaObjective::PredictionForward(const AidaBatch& batch) {
  const int k = weights_.prediction_steps;
  double prediction_ll = 0;
  // Episode slot i reaches t + k when i < num_live(t + k) (slots are sorted longest first).
  for (int t = 0; t + k < batch.num_times(); ++t) {
    for (Eigen::Index i = 0; i < batch.num_live(t + k); ++i) {
      PredictionChain(batch, t, i);
      const auto l = loglik_.col(batch.offsets[t + k] + i);
      const double m = l.maxCoeff();
      prediction_ll += m + std::log((l.array() - m).exp().matrix().dot(prediction_chain_.col(k)));
    }
  }
  return prediction_ll;
}

void AidaObjective::PredictionBackward(const AidaBatch& batch) {
  const int k = weights_.prediction_steps;
  const double mu = weights_.prediction_weight;
  prediction_l_bar_.leftCols(columns_).setZero();
  for (int t = 0; t + k < batch.num_times(); ++t) {
    for (Eigen::Index i = 0; i < batch.num_live(t + k); ++i) {
      PredictionChain(batch, t, i);
      const Eigen::Index jk = batch.offsets[t + k] + i;
      const auto l = loglik_.col(jk);
      p_bar_ = (l.array() - l.maxCoeff()).exp().matrix();
      p_bar_ *= mu / p_bar_.dot(prediction_chain_.col(k));
      prediction_l_bar_.col(jk) += p_bar_.cwiseProduct(prediction_chain_.col(k));
      for (int m = k - 1; m >= 0; --m) {
        const int a = batch.actions[batch.offsets[t + m] + i];
        adjoint_.transition[a].noalias() += prediction_chain_.col(m) * p_bar_.transpose();
        SquareProduct<false>(plan_.transition[a], p_bar_.data(), prediction_next_bar_.data());
        p_bar_.swap(prediction_next_bar_);
      }
      belief_bar_.col(batch.offsets[t] + i) += p_bar_;
    }
  }
}

void AidaObjective::Backward(const AidaBatch& batch, const Eigen::VectorXd& theta, double* gradient) {
  const Eigen::Index N = columns_, S = layout_.num_states;
  adjoint_.Reset(layout_);
  // Policy: dJ/dQ(b_t, a) = e_{a_t} - pi(.|b_t), stored over log_policy_.
  auto q_bar = log_policy_.leftCols(N);
  q_bar = -q_bar.array().exp().matrix();
  for (Eigen::Index j = 0; j < N; ++j) q_bar(batch.actions[j], j) += 1.0;
  adjoint_.q1.noalias() = belief_.leftCols(N) * q_bar.transpose();
  belief_bar_.leftCols(N).noalias() = plan_.q1() * q_bar;
  p_bar_.resize(S);
  // The prediction term reads the log-likelihoods, so before the filter's pass turns them into dJ/dl.
  if (weights_.has_prediction()) PredictionBackward(batch);

  // Filter, backwards in time (see the header for the step adjoint): belief_bar_ becomes
  // bbar - <bbar, b_t> + k_t and scaled_ becomes dJ/dp_t; dJ/dl_t and dJ/dp_0 follow after the pass.
  WithStateCount(S, [&](auto s) { FilterAdjoint<decltype(s)::value>(batch, plan_.transition, weights_.lambda, belief_, belief_bar_, scaled_); });
  if (batch.num_times() > 0) {  // t = 0: no observation term (k_0 = 0), and p_0 is the initial state
    const Eigen::Index live = batch.num_live(0);
    auto b_bar = belief_bar_.leftCols(live);
    const Eigen::RowVectorXd dot = b_bar.cwiseProduct(belief_.leftCols(live)).colwise().sum();
    b_bar.rowwise() -= dot;
    scaled_.leftCols(live) = b_bar.cwiseProduct(scaled_.leftCols(live));
    adjoint_.initial += scaled_.leftCols(live).rowwise().sum();
  }
  loglik_.leftCols(N) = belief_bar_.leftCols(N).cwiseProduct(belief_.leftCols(N));
  // dJ/dT[a] = sum over the steps after action a of b_{t-1} (dJ/dp_t)^T, gathered into one product.
  for (std::size_t a = 0; a < batch.after_action.size(); ++a) {
    const auto& after = batch.after_action[a];
    const auto& before = batch.before_action[a];
    const Eigen::Index n = static_cast<Eigen::Index>(after.size());
    if (n == 0) continue;
    if (gathered_beliefs_.cols() < n) {
      gathered_beliefs_.resize(S, n);
      gathered_p_bar_.resize(S, n);
    }
    for (Eigen::Index m = 0; m < n; ++m) {
      gathered_beliefs_.col(m) = belief_.col(before[m]);
      gathered_p_bar_.col(m) = scaled_.col(after[m]);
    }
    adjoint_.transition[a].noalias() += gathered_beliefs_.leftCols(n) * gathered_p_bar_.leftCols(n).transpose();
  }
  if (weights_.has_prediction()) loglik_.leftCols(N) += prediction_l_bar_.leftCols(N);
  const auto l_bar = loglik_.leftCols(N);
  adjoint_.quadratic.noalias() = l_bar * phi_.leftCols(N).transpose();
  if (layout_.has_flow()) FlowBackward(gradient);
  PlanBackward(layout_, theta.data(), plan_, adjoint_, gradient);
}

void AidaObjective::FlowBackward(double* gradient) {
  const Eigen::Index N = columns_, D = layout_.obs_dim, F = NumQuadraticFeatures(layout_.obs_dim);
  // dJ/dphi_t = C^T dJ/dl_t, then dJ/dx_t through phi's Jacobian.
  auto phi_bar = work_.topLeftCorner(F, N);
  phi_bar.noalias() = plan_.quadratic.transpose() * loglik_.leftCols(N);
  flow_out_bar_.resize(N, 2 * D);
  for (Eigen::Index j = 0; j < N; ++j) {
    const auto x = x_.col(j);
    Eigen::Index k = 0;
    double x_bar[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    AIDA_ASSERT(D <= 8, "flow observation dimension above 8");
    for (Eigen::Index i = 0; i < D; ++i) {
      for (Eigen::Index m = i; m < D; ++m, ++k) {
        x_bar[i] += phi_bar(k, j) * x[m];
        x_bar[m] += phi_bar(k, j) * x[i];
      }
    }
    for (Eigen::Index i = 0; i < D; ++i) x_bar[i] += phi_bar(k + i, j);
    // x_i = (o_i - m_i) exp(-alpha_i) and the log-determinant -sum_i alpha_i enters every state's l_t(s).
    const double det_bar = loglik_.col(j).sum();
    for (Eigen::Index i = 0; i < D; ++i) {
      const double scale = flow_scale_(j, i);
      flow_out_bar_(j, i) = -x_bar[i] * scale;
      flow_out_bar_(j, D + i) = -x_bar[i] * x[i] - det_bar;
    }
  }
  if (flow_precision_ == Precision::kFloat) {
    NetworkBackward(network_float_, gradient);
  } else {
    NetworkBackward(network_double_, gradient);
  }
}

AidaObjectiveValue AidaObjective::Evaluate(const Eigen::VectorXd& theta, const AidaBatch& batch, Eigen::VectorXd* gradient) {
  AIDA_ASSERT(theta.size() == layout_.num_parameters(), "theta size");
  AIDA_ASSERT(batch.observations.rows() == layout_.obs_dim, "observation dimension");
  AIDA_ASSERT(static_cast<int>(batch.after_action.size()) == layout_.num_actions, "batch built for another number of actions");
  ComputePlan(layout_, theta.data(), plan_);
  Reserve(batch.num_columns());
  AidaObjectiveValue value;
  Forward(batch, value);
  if (gradient) {
    AIDA_ASSERT(gradient->size() == theta.size(), "gradient size");
    Backward(batch, theta, gradient->data());
  }
  return value;
}

}  // namespace aida::models
