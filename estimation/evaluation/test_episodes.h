// Which test episodes an evaluation uses: the dataset's test episodes per lane group, and a seeded choice
// among them, shared by `aida evaluate` (Frenet simulator) and `aida-sumo replay` (SUMO) so both see the
// same episodes for the same seed.
#pragma once

#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "preprocess/dataset.h"

namespace aida::evaluation {

// Test episodes of each lane group; an InputError naming `source` when there are none.
std::map<std::string, std::vector<const preprocess::Episode*>> TestEpisodesByGroup(const preprocess::Dataset& dataset,
                                                                                   const std::string& source);

// 0..n-1 in the order of a Fisher-Yates shuffle by `rng`.
std::vector<int> SeededOrder(std::size_t n, std::mt19937_64& rng);

// Up to `count` of `episodes`, chosen by a shuffle seeded with `seed`.
std::vector<const preprocess::Episode*> SeededChoice(const std::vector<const preprocess::Episode*>& episodes, int count,
                                                     std::uint64_t seed);

}  // namespace aida::evaluation
