#include "preprocess/vehicle_split.h"

#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <utility>

#include "core/error.h"
#include "core/random.h"

namespace aida::preprocess {

void SplitByVehicle(std::vector<Episode>& pool, double train_fraction, std::uint64_t seed) {
  AIDA_ASSERT(train_fraction >= 0 && train_fraction <= 1, "train fraction in [0, 1]");
  // Vehicles in order of first appearance, so the shuffle's input does not depend on map ordering.
  std::map<std::pair<std::string, int>, int> vehicle_of;
  std::vector<std::vector<int>> episodes_of;
  for (int i = 0; i < static_cast<int>(pool.size()); ++i) {
    const auto [it, added] = vehicle_of.try_emplace({pool[i].recording, pool[i].track_id}, static_cast<int>(episodes_of.size()));
    if (added) episodes_of.emplace_back();
    episodes_of[it->second].push_back(i);
  }
  std::vector<int> order(episodes_of.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  SeededShuffle(order, rng);
  const long target = static_cast<long>(std::ceil(train_fraction * static_cast<double>(pool.size())));
  long num_train = 0;
  for (int v : order) {
    const Split side = num_train < target ? Split::kTrain : Split::kTest;
    for (int i : episodes_of[v]) pool[i].split = side;
    if (side == Split::kTrain) num_train += static_cast<long>(episodes_of[v].size());
  }
}

}  // namespace aida::preprocess
