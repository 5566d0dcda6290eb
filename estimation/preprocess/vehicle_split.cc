#include "preprocess/vehicle_split.h"

#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "core/error.h"
#include "core/random.h"

namespace aida::preprocess {

std::vector<char> FirstSideByVehicle(const std::vector<VehicleKey>& vehicle_of_episode, double first_fraction, std::uint64_t seed) {
  AIDA_ASSERT(first_fraction >= 0 && first_fraction <= 1, "fraction in [0, 1]");
  std::map<VehicleKey, int> index_of;
  std::vector<std::vector<int>> episodes_of;
  for (int i = 0; i < static_cast<int>(vehicle_of_episode.size()); ++i) {
    const auto [it, added] = index_of.try_emplace(vehicle_of_episode[i], static_cast<int>(episodes_of.size()));
    if (added) episodes_of.emplace_back();
    episodes_of[it->second].push_back(i);
  }
  std::vector<int> order(episodes_of.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  SeededShuffle(order, rng);
  const long target = static_cast<long>(std::ceil(first_fraction * static_cast<double>(vehicle_of_episode.size())));
  std::vector<char> first(vehicle_of_episode.size(), 0);
  long num_first = 0;
  for (int v : order) {
    if (num_first >= target) break;
    for (int i : episodes_of[v]) first[i] = 1;
    num_first += static_cast<long>(episodes_of[v].size());
  }
  return first;
}

void SplitByVehicle(std::vector<Episode>& pool, double train_fraction, std::uint64_t seed) {
  std::vector<VehicleKey> vehicles;
  vehicles.reserve(pool.size());
  for (const Episode& e : pool) vehicles.emplace_back(e.recording, e.track_id);
  const std::vector<char> train = FirstSideByVehicle(vehicles, train_fraction, seed);
  for (std::size_t i = 0; i < pool.size(); ++i) pool[i].split = train[i] ? Split::kTrain : Split::kTest;
}

}  // namespace aida::preprocess
