// The bi-level MAP objective of AIDA on a batch of demonstrations, with its exact gradient by hand-derived
// adjoints (DESIGN.md sec. 4):
//   J = sum_episodes [ sum_t log pi(a_t|b_t) + lambda sum_{t>=1} log sigma(o_t|b_{t-1},a_{t-1})
//                      + mu sum_{t+k<T} log sigma_k(o_{t+k}|b_t,a_t..a_{t+k-1}) ],
// the last the authors' code's k-step observation prediction (off unless mu > 0): the belief b_t carried k
// steps ahead through the recorded actions without observing, p_0 = b_t, p_{m+1} = T[a_{t+m}]^T p_m, and
// sigma_k(o|.) = sum_s O(o|s) p_k(s). Its adjoint, with e = exp(l_{t+k} - max) and z = <e, p_k>:
//   dJ/dl_{t+k} += mu e*p_k / z,  pbar_k = mu e / z,  pbar_m = T[a_{t+m}] pbar_{m+1},
//   dJ/dT[a_{t+m}] += p_m pbar_{m+1}^T,  dJ/db_t += pbar_0.
//
// The filter runs in scaled linear space, which is the log-space recursion of belief_filter.h with every
// exponential shifted by the step's maximum log-likelihood:
//   w = exp(l_t - max l_t) * p_t,  b_t = w / sum w,  log sigma_t = max l_t + log sum w,  p_t = T[a_{t-1}]^T b_{t-1}.
// Adjoint of one step, with bbar = dJ/db_t and k_t = lambda (t >= 1) or 0:
//   dJ/dl_t = (bbar - <bbar, b_t> + k_t) * b_t,   dJ/dp_t = (bbar - <bbar, b_t> + k_t) * exp(l_t - max) / sum w,
//   dJ/db_{t-1} += T[a_{t-1}] dJ/dp_t,   dJ/dT[a_{t-1}] += b_{t-1} (dJ/dp_t)^T,
// the last summed after the pass as one matrix product per action over the steps that followed it.
// The batch is time-major with episodes sorted by length, so the live episodes at step t are a prefix and
// each step of the filter is a loop over contiguous columns. Workspaces grow to the largest batch and are
// reused; after that, Evaluate allocates only a few times per call (the plan, the flow's activations), never per step.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "models/aida_layout.h"
#include "models/aida_plan.h"
#include "models/aida_reference.h"

namespace aida::models {

struct AidaBatch {
  Eigen::MatrixXd observations;       // D x N; column offsets[t] + i is step t of the i-th longest episode
  std::vector<int> actions;           // N
  std::vector<Eigen::Index> offsets;  // T_max + 1 column offsets
  std::vector<int> episodes;          // sequence index of each batch slot (longest first)
  // Per action a: the columns j of the steps t >= 1 whose previous action a_{t-1} = a, and the columns of
  // those previous steps (for the transition adjoint as one product per action).
  std::vector<std::vector<Eigen::Index>> after_action, before_action;
  int num_times() const { return static_cast<int>(offsets.size()) - 1; }
  Eigen::Index num_live(int t) const { return offsets[t + 1] - offsets[t]; }
  Eigen::Index num_columns() const { return offsets.back(); }
};

// Time-major batch of `sequences[indices]`; actions index 0..num_actions-1.
AidaBatch MakeAidaBatch(const std::vector<AidaSequence>& sequences, const std::vector<int>& indices, int num_actions);

struct AidaObjectiveValue {
  double policy_log_likelihood = 0;       // sum_t log pi(a_t|b_t)
  double observation_log_likelihood = 0;  // sum_{t>=1} log sigma(o_t|b_{t-1},a_{t-1})
  double prediction_log_likelihood = 0;   // sum_{t+k<T} log sigma_k(o_{t+k}|b_t,a_t..a_{t+k-1}); 0 when off
  Eigen::Index num_steps = 0;
  double objective(const AidaObjectiveWeights& w) const {
    return policy_log_likelihood + w.lambda * observation_log_likelihood + w.prediction_weight * prediction_log_likelihood;
  }
};

class AidaObjective {
 public:
  // `flow_precision`: the arithmetic of the flow network's passes (mlp.h); the rest of the objective, and the
  // flow's input and output transforms, are double.
  AidaObjective(AidaLayout layout, AidaObjectiveWeights weights, Precision flow_precision = Precision::kDouble);

  // J on `batch`; adds dJ/dtheta to `gradient` (size num_parameters) when non-null.
  AidaObjectiveValue Evaluate(const Eigen::VectorXd& theta, const AidaBatch& batch, Eigen::VectorXd* gradient);

  // After Evaluate: b_t (S x N) and log pi(.|b_t) (A x N) in the batch's column order.
  Eigen::Block<const Eigen::MatrixXd, Eigen::Dynamic, Eigen::Dynamic, true> beliefs() const { return belief_.leftCols(columns_); }
  Eigen::Block<const Eigen::MatrixXd, Eigen::Dynamic, Eigen::Dynamic, true> log_policies() const { return log_policy_.leftCols(columns_); }
  const AidaPlan& plan() const { return plan_; }

 private:
  void Reserve(Eigen::Index columns);
  void Forward(const AidaBatch& batch, AidaObjectiveValue& value);
  void Backward(const AidaBatch& batch, const Eigen::VectorXd& theta, double* gradient);
  // The flow network's buffers in its arithmetic T: weights (times the MADE mask), input rows, activations,
  // the output's gradient and the weights' gradient.
  template <typename T>
  struct FlowNetwork {
    Eigen::Matrix<T, Eigen::Dynamic, 1> weights, gradient;
    MatrixX<T> input, output, output_bar;
    std::vector<MatrixX<T>> activations;
  };
  void FlowForward(const AidaBatch& batch);
  void FlowBackward(double* gradient);
  template <typename T>
  void NetworkForward(FlowNetwork<T>& net, const AidaBatch& batch);
  template <typename T>
  void NetworkBackward(FlowNetwork<T>& net, double* gradient);
  // The k-step prediction term: its value, and its adjoint into belief_bar_, adjoint_.transition and
  // prediction_l_bar_ (added to dJ/dl after the filter's backward pass).
  double PredictionForward(const AidaBatch& batch);
  void PredictionBackward(const AidaBatch& batch);
  // p_0..p_k of the prediction from column j = offsets[t] + i, into prediction_chain_.
  void PredictionChain(const AidaBatch& batch, int t, Eigen::Index i);

  AidaLayout layout_;
  AidaObjectiveWeights weights_;
  AidaPlan plan_;
  PlanAdjoint adjoint_;
  Eigen::Index columns_ = 0;
  // Workspaces (capacity columns; the first columns_ are live).
  Eigen::MatrixXd x_;           // D x N flow output (observations when there is no flow)
  Eigen::MatrixXd phi_;         // F x N quadratic features of x
  Eigen::MatrixXd loglik_;      // S x N log O(o_t|s); reused for dJ/dl_t in the backward pass
  Eigen::MatrixXd scaled_;      // S x N exp(l_t - max) / sum w
  Eigen::RowVectorXd column_max_, normaliser_;  // N: max_s l_t(s) and sum w of each step
  Eigen::RowVectorXd policy_max_, policy_sum_;  // N: max_a Q(b_t, a) (then the log-sum-exp) and sum exp(Q - max)
  Eigen::MatrixXd belief_;      // S x N b_t
  Eigen::MatrixXd log_policy_;  // A x N log pi(.|b_t); reused for dJ/dQ(b_t,.) in the backward pass
  Eigen::MatrixXd belief_bar_;  // S x N dJ/db_t
  Eigen::MatrixXd work_;        // F x N or 2D x N scratch
  Eigen::MatrixXd gathered_beliefs_, gathered_p_bar_;  // S x (steps after one action)
  Eigen::VectorXd p_bar_;       // S
  Eigen::MatrixXd prediction_chain_;  // S x (k + 1) p_0..p_k of one prediction
  Eigen::MatrixXd prediction_l_bar_;  // S x N the prediction term's dJ/dl_t
  Eigen::VectorXd prediction_next_bar_;  // S scratch of the prediction's backward pass
  // Flow: the network in its precision, its output (N x 2D: m, alpha) and the output's gradient in double.
  Precision flow_precision_;
  FlowNetwork<double> network_double_;
  FlowNetwork<float> network_float_;
  MatrixX<double> flow_out_, flow_out_bar_;
  MatrixX<double> flow_scale_;  // N x D exp(-alpha)
};

}  // namespace aida::models
