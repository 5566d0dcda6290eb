// The train/test split of the split group by vehicle (DESIGN.md sec. 3): all episodes of one vehicle, i.e.
// one (recording, track id), land on the same side, so the dense test set is vehicles no model has seen.
// One track cut into several episodes (lead change, merge gap, track gap) never straddles the split.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "preprocess/dataset.h"

namespace aida::preprocess {

// One vehicle: (recording, track id).
using VehicleKey = std::pair<std::string, int>;

// For episodes whose vehicles are `vehicle_of_episode`: 1 for the episodes of the first side, 0 for the rest.
// Vehicles are taken in a seeded shuffled order (of first appearance) and go to the first side until it
// holds at least ceil(first_fraction x episodes) episodes. Preconditions: 0 <= first_fraction <= 1.
std::vector<char> FirstSideByVehicle(const std::vector<VehicleKey>& vehicle_of_episode, double first_fraction, std::uint64_t seed);

// Sets `split` of every episode of `pool` by FirstSideByVehicle, training first. Vehicles are taken in a seeded shuffled order and go to the
// training side until it holds at least ceil(train_fraction x episodes) episodes; the rest are test. With one
// episode per vehicle this is the episode split of ceil(train_fraction x N) training episodes.
// Preconditions: 0 <= train_fraction <= 1.
void SplitByVehicle(std::vector<Episode>& pool, double train_fraction, std::uint64_t seed);

}  // namespace aida::preprocess
