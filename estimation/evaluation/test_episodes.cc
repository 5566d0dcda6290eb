#include "evaluation/test_episodes.h"

#include <algorithm>
#include <numeric>

#include "core/error.h"
#include "core/random.h"

namespace aida::evaluation {

std::map<std::string, std::vector<const preprocess::Episode*>> TestEpisodesByGroup(const preprocess::Dataset& dataset,
                                                                                   const std::string& source) {
  std::map<std::string, std::vector<const preprocess::Episode*>> by_group;
  for (const auto& e : dataset.episodes) {
    if (e.split == preprocess::Split::kTest) by_group[e.group].push_back(&e);
  }
  if (by_group.empty()) throw InputError({source, 0, "episodes"}, "no test episodes");
  return by_group;
}

std::vector<int> SeededOrder(std::size_t n, std::mt19937_64& rng) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  SeededShuffle(order, rng);
  return order;
}

std::vector<const preprocess::Episode*> SeededChoice(const std::vector<const preprocess::Episode*>& episodes, int count,
                                                     std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<int> order = SeededOrder(episodes.size(), rng);
  order.resize(std::min<std::size_t>(order.size(), static_cast<std::size_t>(std::max(count, 0))));
  std::vector<const preprocess::Episode*> chosen;
  for (int i : order) chosen.push_back(episodes[i]);
  return chosen;
}

}  // namespace aida::evaluation
