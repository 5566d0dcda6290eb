// Logistic-regression classifier of merge / lane-change frames (paper Sec. V-B, reference code's
// classify_tail_merging). Heuristic labels: the head (first 30 %) or tail (last 30 %) of a car-following
// segment is labelled "merging" when |d| at the segment's first / last frame exceeds 1.2 m. Features per
// frame: |d|, |d_dot|, |d_ddot|, |heading error|, z-scored. The model p = sigmoid(w . z + b) is fitted by
// class-weighted (merging x2), L2-regularised (C = 1, as sklearn's default) maximum likelihood with Ceres'
// L-BFGS; frames with p > 0.5 are merging.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace aida::preprocess {

inline constexpr int kMergeFeatures = 4;
// DontAlign: the classifier lives in aida::ceres_fits, built for another instruction set than its callers,
// so the types that cross that boundary must have one layout whatever Eigen's alignment settings.
using MergeFeatures = Eigen::Matrix<double, kMergeFeatures, 1, Eigen::DontAlign>;

struct MergeClassifierOptions {
  double merging_class_weight = 2.0;
  double l2_inverse_strength = 1.0;  // C: objective = sum_i w_i NLL_i + |w|^2 / (2 C)
  double threshold = 0.5;
};

struct MergeClassifier {
  MergeFeatures mean = MergeFeatures::Zero(), scale = MergeFeatures::Ones();  // z-scoring
  MergeFeatures weights = MergeFeatures::Zero();
  double bias = 0;
  bool fitted = false;     // false when labels had one class only (then Predict uses no model)
  bool converged = false;  // L-BFGS reported convergence
  int num_iterations = 0;

  double Probability(const MergeFeatures& x) const;
};

// Fits on frames with heuristic labels (1 = merging). With a single class present, returns an unfitted
// classifier (callers then keep the heuristic labels).
MergeClassifier FitMergeClassifier(const std::vector<MergeFeatures>& features, const std::vector<int>& labels,
                                   const MergeClassifierOptions& options = {});

}  // namespace aida::preprocess
