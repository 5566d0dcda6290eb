#include "training/aida_demonstration_edit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "features/car_following_features.h"
#include "models/aida_objective.h"

namespace aida::training {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

constexpr double kStep_s = 0.1;
constexpr double kLeadSpeed_mps = 10;  // any: the observation sees only gap, closing and tau^-1
const double kLogFloor = std::log(models::kAddedProbabilityFloor);  // as the direct edit floors its probabilities

// The added states' models with the bound of their region: the near-crash bands', then s_c's.
struct Region {
  const models::AddedState* state;
  double min_gap_m, max_gap_m, min_closing_mps, max_closing_mps;
  const models::NearCrashRegion* band;  // null for the close-gap region (no boundary in closing speed)
};

std::vector<Region> RegionsOf(const models::NearCrashEdit& edit) {
  std::vector<Region> regions;
  for (std::size_t b = 0; b < edit.near_crash.size(); ++b) {
    const models::NearCrashRegion& r = edit.bands[b];
    // The grid spans the gaps the band holds: up to its boundary at its fastest closing (a band of slow
    // closing reaches only a few metres; over the whole gap range its grid kept 2 of 64 starts).
    regions.push_back({&edit.near_crash[b], r.min_gap_m, std::min(r.max_gap_m, r.BoundaryGap(r.max_closing_mps)), r.min_closing_mps,
                       r.max_closing_mps, &r});
  }
  if (edit.close_gap.state >= 0) {
    const models::NearCrashRegion& r = edit.region;
    regions.push_back({&edit.close_gap, r.min_gap_m, edit.close_gap_m, 0.0, r.min_closing_mps, nullptr});
  }
  return regions;
}

// The learned action whose mean acceleration is nearest 0: the demonstrator's hold.
int HoldAction(const models::NearCrashEdit& edit) {
  int hold = edit.action_offset;
  for (int w = edit.action_offset; w < edit.layout.num_actions; ++w) {
    if (std::abs(edit.action_means_mps2[w]) < std::abs(edit.action_means_mps2[hold])) hold = w;
  }
  return hold;
}

}  // namespace

void DemonstrationEditOptions::Validate() const {
  Require(epochs >= 1, "the fine-tuning needs at least 1 epoch");
  Require(grid >= 2, "the demonstrations' grid needs at least 2 points per axis");
  Require(hold_steps >= 0, "the hold steps must be >= 0");
  Require(initial_escape > 0 && initial_escape < 1, "the initial escape probability must lie in (0, 1)");
  Require(std::isfinite(learning_rate) && learning_rate > 0, "the learning rate must be positive");
  Require(batch_episodes >= 1, "a batch needs at least 1 episode");
}

std::vector<models::AidaSequence> NearCrashDemonstrations(const models::NearCrashEdit& edit, const models::InputScaling& scaling,
                                                          const DemonstrationEditOptions& options) {
  options.Validate();
  const double brake_mps2 = -edit.action_means_mps2[0];
  Require(brake_mps2 > 0, "the strongest action does not brake");
  const int hold = HoldAction(edit);
  const double width_m = edit.region.lead_width_m;
  const auto observe = [&](double gap_m, double closing_mps) {
    return scaling.Scale(features::ObserveGap(gap_m, kLeadSpeed_mps + closing_mps, kLeadSpeed_mps, width_m));
  };
  std::vector<models::AidaSequence> demonstrations;
  for (const Region& r : RegionsOf(edit)) {
    const int n = options.grid;
    for (int i = 0; i < n; ++i) {
      const double gap0_m = r.min_gap_m + (r.max_gap_m - r.min_gap_m) * (i + 0.5) / n;
      for (int j = 0; j < n; ++j) {
        const double closing0_mps = r.min_closing_mps + (r.max_closing_mps - r.min_closing_mps) * (j + 0.5) / n;
        if (r.band && !r.band->Contains(gap0_m, -closing0_mps)) continue;
        // Only starts the strongest action resolves: braking into a contact demonstrates nothing to follow.
        if (closing0_mps * closing0_mps / (2 * brake_mps2) >= gap0_m - r.min_gap_m) continue;
        std::vector<Eigen::Vector3d> observations;
        models::AidaSequence s;
        double gap_m = gap0_m, closing_mps = closing0_mps;
        while (closing_mps > 0) {
          observations.push_back(observe(gap_m, closing_mps));
          s.actions.push_back(0);
          const double next_mps = std::max(0.0, closing_mps - brake_mps2 * kStep_s);
          gap_m -= 0.5 * (closing_mps + next_mps) * kStep_s;
          closing_mps = next_mps;
        }
        // Standing closer than the close gap, the demonstrator keeps the brake on (the speed stays 0) until
        // the leader pulls away, as the direct edit's close-gap state makes it; farther back it holds.
        const bool keeps_braking = edit.close_gap.state >= 0 && gap_m <= edit.close_gap_m;
        for (int k = 0; k < options.hold_steps; ++k) {
          observations.push_back(observe(gap_m, 0.0));
          s.actions.push_back(keeps_braking ? 0 : hold);
        }
        s.observations.resize(3, static_cast<Eigen::Index>(observations.size()));
        for (std::size_t k = 0; k < observations.size(); ++k) s.observations.col(static_cast<Eigen::Index>(k)) = observations[k];
        demonstrations.push_back(std::move(s));
      }
    }
  }
  Require(!demonstrations.empty(), "no start of the regions can be resolved by the strongest action");
  return demonstrations;
}

Eigen::VectorXd DemonstrationEditMask(const models::AidaLayout& learned, const models::NearCrashEdit& edit) {
  const models::AidaLayout& wide = edit.layout;
  Eigen::VectorXd mask = Eigen::VectorXd::Zero(wide.num_parameters());
  const std::vector<int> added = edit.added_states();
  for (int w = 0; w < wide.num_actions; ++w) {
    for (int d : added) {
      for (int to = 0; to < wide.num_states; ++to) mask[wide.transition_index(w, d, to)] = 1;
    }
  }
  if (edit.action_offset > 0) {
    for (int s = 0; s < learned.num_states; ++s) {
      for (int to = 0; to < wide.num_states; ++to) mask[wide.transition_index(0, s, to)] = 1;
    }
  }
  for (int d : added) mask[wide.preference_offset() + d] = 1;
  return mask;
}

Eigen::VectorXd UninformedStart(const models::AidaLayout& learned, const Eigen::VectorXd& theta, const models::NearCrashEdit& edit,
                                double initial_escape) {
  const models::AidaLayout& wide = edit.layout;
  const int S = learned.num_states;
  Eigen::VectorXd out = edit.parameters;
  const std::vector<int> added = edit.added_states();
  for (const Region& r : RegionsOf(edit)) {
    const int d = r.state->state;
    for (int w = 0; w < wide.num_actions; ++w) {
      for (int s = 0; s < S; ++s) out[wide.transition_index(w, d, s)] = std::max(std::log(initial_escape * r.state->escape_target[s]), kLogFloor);
      for (int other : added) out[wide.transition_index(w, d, other)] = kLogFloor;
      out[wide.transition_index(w, d, d)] = std::log(1 - initial_escape);
    }
    out[wide.preference_offset() + d] = theta.segment(learned.preference_offset(), S).mean();
  }
  if (edit.action_offset > 0) {
    // E from a learned state as the learned strongest brake (learned action 0, the means being sorted):
    // its learned logits and the same eps into the added states.
    for (int s = 0; s < S; ++s) {
      for (int to = 0; to < wide.num_states; ++to) out[wide.transition_index(0, s, to)] = edit.parameters[wide.transition_index(edit.action_offset, s, to)];
    }
  }
  return out;
}

DemonstrationEditResult EditByDemonstration(const models::AidaLayout& learned, const Eigen::VectorXd& theta, const models::NearCrashEdit& edit,
                                            const models::InputScaling& scaling, const std::vector<models::AidaSequence>& training,
                                            const models::AidaObjectiveWeights& weights, const DemonstrationEditOptions& options) {
  options.Validate();
  DemonstrationEditResult result;
  std::vector<models::AidaSequence> episodes = training;
  const std::vector<models::AidaSequence> demonstrations = NearCrashDemonstrations(edit, scaling, options);
  result.demonstrations = static_cast<int>(demonstrations.size());
  for (const models::AidaSequence& s : demonstrations) result.demonstration_steps += s.num_steps();
  episodes.insert(episodes.end(), demonstrations.begin(), demonstrations.end());
  const Eigen::VectorXd mask = DemonstrationEditMask(learned, edit);
  result.tuned_parameters = static_cast<int>(mask.sum());

  TrainOptions train;
  train.epochs = options.epochs;
  train.batch_episodes = options.batch_episodes;
  train.adam.learning_rate = options.learning_rate;
  train.adam.learning_rate_scale = mask;  // frozen parameters move by exactly 0
  train.seed = options.seed;
  train.progress = options.progress;
  const int num_actions = edit.layout.num_actions;
  models::AidaObjective objective(edit.layout, weights, models::Precision::kFloat);
  const auto loss = [&](const Eigen::VectorXd& parameters, const std::vector<int>& batch_episodes, Eigen::VectorXd* gradient) {
    const models::AidaBatch batch = models::MakeAidaBatch(episodes, batch_episodes, num_actions);
    if (gradient) gradient->setZero(parameters.size());
    const models::AidaObjectiveValue v = objective.Evaluate(parameters, batch, gradient);
    const double scale = -1.0 / static_cast<double>(std::max<Eigen::Index>(1, v.num_steps));
    // Only the tuned parameters' gradient, so clipping sees their norm alone.
    if (gradient) *gradient = gradient->cwiseProduct(mask) * scale;
    return scale * v.objective(weights);
  };
  result.train = TrainModel("edit by demonstration", UninformedStart(learned, theta, edit, options.initial_escape), loss,
                            [&](int e) { return episodes[e].num_steps(); }, static_cast<int>(episodes.size()), train);
  result.parameters = result.train.parameters;
  return result;
}

}  // namespace aida::training
