// Reusable invariant checks for discrete distributions (gtest assertions).
#pragma once

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace aida::testing {

// Non-negative entries summing to 1 within `tolerance`.
inline ::testing::AssertionResult IsProbabilityVector(const Eigen::VectorXd& p, double tolerance = 1e-12) {
  if ((p.array() < 0).any()) return ::testing::AssertionFailure() << "negative entry in " << p.transpose();
  if (std::abs(p.sum() - 1.0) > tolerance) return ::testing::AssertionFailure() << "sums to " << p.sum();
  return ::testing::AssertionSuccess();
}

// Every row a probability vector.
inline ::testing::AssertionResult IsRowStochastic(const Eigen::MatrixXd& m, double tolerance = 1e-12) {
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    const auto result = IsProbabilityVector(m.row(r).transpose(), tolerance);
    if (!result) return ::testing::AssertionFailure() << "row " << r << ": " << result.message();
  }
  return ::testing::AssertionSuccess();
}

}  // namespace aida::testing
