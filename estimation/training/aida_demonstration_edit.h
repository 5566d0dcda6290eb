// Model editing by demonstration: the second way issue 16 asks to compare with the direct edit of
// models/aida_edit.h. Both add the same states for near-crash (and close-gap) observations, with the same
// Gaussians (a crash-free dataset says nothing else about where those observations lie), and keep every
// learned parameter bit for bit. They differ in where the added states' dynamics and preferences come from:
//   direct         set by hand from the interpretable structure: the lowest preference, an escape whose
//                  probability grows with the braking, an emergency stop from a learned state that leads
//                  into the near-crash states (misuse);
//   demonstration  learned: synthetic near-crash demonstrations (below) join the training episodes, and the
//                  AIDA objective (bi-level MAP, aida_objective.h) is maximised over the added parameters
//                  only, from uninformed values.
//
// Tuned parameters (every other one is frozen: its gradient is zeroed and its learning rate is 0):
//   T[w](d, .)   every added state's row, under every action w (its escape and self-transition);
//   T[E](s, .)   with an emergency-brake action E, its rows from the learned states (what an emergency stop
//                leads to in normal driving: the real episodes never brake that hard, so their likelihood
//                pushes its value down);
//   P~(d)        the added states' preference logits.
// Entry into the added states (T[a](s, d) = eps for learned s, a) and their prior stay the direct edit's:
// recognising a near-crash is the observation model's part, the same in both ways. So does the opening state
// s_o whole (models/aida_edit.h, with its --opening-response): it is no near-crash state.
//
// Uninformed start: T[w](d, d) = 1 - e0 and T[w](d, s) = e0 q_d(s) for every action alike (q_d the learned
// states that explain the region, as in the direct edit), P~(d) = the learned states' mean preference logit,
// and T[E](s, .) = the learned strongest brake's row with eps into each added state.
//
// A demonstration (time step dt = 0.1 s; lead at constant speed, so only the gap d, the closing speed c and
// tau^-1 = InverseTimeToCollision(d, -c, W) matter): from a start (d_0, c_0) at a cell centre of a grid x grid
// grid over an added state's region (the gaps it holds, up to its boundary at its fastest closing, by its
// closing speeds) that the strongest action can still resolve (c_0^2 / (2 |m_0|) < d_0 - min_gap), the demonstrator
// brakes with action 0 (E, or the learned strongest brake), c' = max(0, c - |m_0| dt), d' = d - (c + c') dt / 2,
// until the closing stops; then holds for `hold_steps` steps at c = 0: with the learned action whose mean is
// nearest 0, or, standing closer than the close gap, with the brake still on (action 0: the speed stays 0; the
// direct edit's close-gap state holds the car the same way until its leader pulls away, because a learned
// policy there creeps). Each step is labelled with its action.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "models/aida_edit.h"
#include "models/aida_reference.h"
#include "training/bc_mlp_trainer.h"

namespace aida::training {

struct DemonstrationEditOptions {
  int epochs = 100;               // fine-tuning epochs over the training episodes and the demonstrations
  int grid = 8;                   // start points per axis (gap x closing speed) of each added state's region
  int hold_steps = 10;            // steps the demonstrator holds after the closing has stopped
  double initial_escape = 0.1;    // e0 of the uninformed start
  double learning_rate = 0.01;    // Adam's (the paper's training rate)
  int batch_episodes = 100;
  std::uint64_t seed = 0;
  bool progress = true;
  void Validate() const;          // throws std::invalid_argument naming the option
};

// The demonstrations above, z-scored by `scaling`, with the actions of `edit.layout`.
std::vector<models::AidaSequence> NearCrashDemonstrations(const models::NearCrashEdit& edit, const models::InputScaling& scaling,
                                                          const DemonstrationEditOptions& options);

// 1 at the tuned parameters of `edit.layout`, 0 elsewhere.
Eigen::VectorXd DemonstrationEditMask(const models::AidaLayout& learned, const models::NearCrashEdit& edit);

// The direct edit's parameters with the tuned ones at their uninformed start.
Eigen::VectorXd UninformedStart(const models::AidaLayout& learned, const Eigen::VectorXd& theta, const models::NearCrashEdit& edit,
                                double initial_escape);

struct DemonstrationEditResult {
  Eigen::VectorXd parameters;  // of edit.layout
  TrainResult train;           // the fine-tuning curve
  int demonstrations = 0, demonstration_steps = 0, tuned_parameters = 0;
};

// Fine-tunes the tuned parameters from the uninformed start on `training` (the real training episodes,
// labelled with the edited discretisation) plus the demonstrations, maximising the AIDA objective with
// `weights` (the model's own lambda).
DemonstrationEditResult EditByDemonstration(const models::AidaLayout& learned, const Eigen::VectorXd& theta, const models::NearCrashEdit& edit,
                                            const models::InputScaling& scaling, const std::vector<models::AidaSequence>& training,
                                            const models::AidaObjectiveWeights& weights, const DemonstrationEditOptions& options);

}  // namespace aida::training
