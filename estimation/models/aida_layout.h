// Parameter layout of the active inference driving agent (AIDA, paper Sec. II-IV, DESIGN.md sec. 4). All
// parameters live in one flat vector theta so optimisers, gradient checks and model files see one array:
//
//   transition logits   A x S x S   T[a](s'|s) = softmax_{s'} of logits[a](s, s'), stored per action as a
//                                   column-major S x S matrix (row s = from, column s' = to)
//   preference logits   S           P~(s) = softmax
//   initial logits      S           p_0(s) = softmax, the prior before the first observation
//   means               S x D       mu_s of the per-state Gaussian, column s
//   Cholesky factors    per block:  D log-diagonals eta (L_ii = exp(eta_i)), then the strictly lower entries
//                                   row by row ((1,0), (2,0), (2,1), ...); full: S blocks, tied: one block,
//                                   diagonal: S blocks of D log-diagonals only
//   flow                MADE D -> h -> h -> 2D (masked MLP), present when flow_hidden > 0
#pragma once

#include <Eigen/Core>
#include <string>

#include "models/mlp.h"

namespace aida::models {

enum class CovarianceType { kFull, kDiagonal, kTied };

inline const char* CovarianceName(CovarianceType c) {
  return c == CovarianceType::kFull ? "full" : c == CovarianceType::kDiagonal ? "diagonal" : "tied";
}

struct AidaLayout {
  int num_states = 20;   // S
  int num_actions = 15;  // A, from the discretisation
  int obs_dim = 3;       // D: z-scored (gap, rel_speed, tau_inv)
  int horizon = 30;      // H, planning steps of 0.1 s
  CovarianceType covariance = CovarianceType::kFull;
  int flow_hidden = 0;   // 0: plain Gaussians; h > 0: a shared MADE affine flow with two hidden layers of h

  Eigen::Index transition_offset() const { return 0; }
  Eigen::Index num_transition() const { return static_cast<Eigen::Index>(num_actions) * num_states * num_states; }
  // Index of the transition logit (from, to) of action a (column-major per action).
  Eigen::Index transition_index(int a, int from, int to) const {
    const Eigen::Index S = num_states;
    return transition_offset() + a * S * S + to * S + from;
  }
  Eigen::Index preference_offset() const { return transition_offset() + num_transition(); }
  Eigen::Index initial_offset() const { return preference_offset() + num_states; }
  Eigen::Index mean_offset() const { return initial_offset() + num_states; }
  Eigen::Index cholesky_offset() const { return mean_offset() + static_cast<Eigen::Index>(num_states) * obs_dim; }
  int num_cholesky_blocks() const { return covariance == CovarianceType::kTied ? 1 : num_states; }
  int cholesky_block_size() const {
    return covariance == CovarianceType::kDiagonal ? obs_dim : obs_dim * (obs_dim + 1) / 2;
  }
  int cholesky_block_of_state(int s) const { return covariance == CovarianceType::kTied ? 0 : s; }
  Eigen::Index flow_offset() const {
    return cholesky_offset() + static_cast<Eigen::Index>(num_cholesky_blocks()) * cholesky_block_size();
  }
  bool has_flow() const { return flow_hidden > 0; }
  MlpLayout flow_layout() const { return MlpLayout({obs_dim, flow_hidden, flow_hidden, 2 * obs_dim}); }
  Eigen::Index num_flow() const { return has_flow() ? flow_layout().num_parameters() : 0; }
  Eigen::Index num_parameters() const { return flow_offset() + num_flow(); }
};

}  // namespace aida::models
