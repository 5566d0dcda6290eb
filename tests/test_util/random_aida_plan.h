// An AIDA plan from seeded random parameters (each ~ N(0, 0.3^2)): a valid model of any layout for agent
// tests and benchmarks that need no trained one.
#pragma once

#include <cstdint>
#include <memory>
#include <random>

#include "models/aida_layout.h"
#include "models/aida_plan.h"

namespace aida::testing {

inline std::shared_ptr<const models::AidaPlan> RandomAidaPlan(const models::AidaLayout& layout, std::uint64_t seed = 4) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 0.3);
  Eigen::VectorXd theta(layout.num_parameters());
  for (Eigen::Index k = 0; k < theta.size(); ++k) theta[k] = normal(rng);
  auto plan = std::make_shared<models::AidaPlan>();
  models::ComputePlan(layout, theta.data(), *plan);
  return plan;
}

}  // namespace aida::testing
