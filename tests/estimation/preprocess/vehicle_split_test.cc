#include "preprocess/vehicle_split.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

namespace aida::preprocess {
namespace {

// A pool of `vehicles` vehicles over two recordings (the same track id in both: different vehicles), each cut
// into 1..5 episodes, in an interleaved order as preprocessing produces them.
std::vector<Episode> RandomPool(int vehicles, std::mt19937_64& rng) {
  std::vector<Episode> pool;
  for (int v = 0; v < vehicles; ++v) {
    const int pieces = 1 + static_cast<int>(rng() % 5);
    for (int k = 0; k < pieces; ++k) {
      Episode e;
      e.recording = v % 2 == 0 ? "a/vehicle_tracks_000" : "a/vehicle_tracks_001";
      e.track_id = v / 2;
      e.track_segment = k;
      pool.push_back(e);
    }
  }
  for (int i = static_cast<int>(pool.size()) - 1; i > 0; --i) std::swap(pool[i], pool[rng() % (i + 1)]);
  return pool;
}

TEST(SplitByVehicle, NoVehicleIsOnBothSidesAndTheTrainShareIsTheSmallestReachingTheTarget) {
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    std::mt19937_64 rng(seed + 1000);
    std::vector<Episode> pool = RandomPool(1 + static_cast<int>(seed % 40), rng);
    const double fraction = 0.7;
    SplitByVehicle(pool, fraction, seed);
    std::map<std::pair<std::string, int>, std::set<Split>> sides;
    std::map<std::pair<std::string, int>, long> count;
    long train = 0;
    for (const Episode& e : pool) {
      sides[{e.recording, e.track_id}].insert(e.split);
      ++count[{e.recording, e.track_id}];
      train += e.split == Split::kTrain;
    }
    long largest_train_vehicle = 0;
    for (const auto& [vehicle, s] : sides) {
      ASSERT_EQ(s.size(), 1u) << "seed " << seed << ": vehicle " << vehicle.first << " " << vehicle.second << " on both sides";
      if (*s.begin() == Split::kTrain) largest_train_vehicle = std::max(largest_train_vehicle, count[vehicle]);
    }
    const long target = static_cast<long>(std::ceil(fraction * static_cast<double>(pool.size())));
    EXPECT_GE(train, target) << "seed " << seed;
    EXPECT_LT(train - largest_train_vehicle, target) << "seed " << seed << ": one vehicle too many on the training side";
  }
}

TEST(SplitByVehicle, SameSeedSameSplitOtherSeedOtherSplit) {
  std::mt19937_64 rng(5);
  const std::vector<Episode> pool = RandomPool(30, rng);
  auto train_of = [&](std::uint64_t seed) {
    std::vector<Episode> p = pool;
    SplitByVehicle(p, 0.7, seed);
    std::vector<int> train;
    for (std::size_t i = 0; i < p.size(); ++i) train.push_back(p[i].split == Split::kTrain);
    return train;
  };
  EXPECT_EQ(train_of(3), train_of(3));
  EXPECT_NE(train_of(3), train_of(4));
}

TEST(SplitByVehicle, FractionsZeroAndOnePutEverythingOnOneSide) {
  std::mt19937_64 rng(6);
  std::vector<Episode> pool = RandomPool(12, rng);
  SplitByVehicle(pool, 0.0, 1);
  for (const Episode& e : pool) EXPECT_EQ(e.split, Split::kTest);
  SplitByVehicle(pool, 1.0, 1);
  for (const Episode& e : pool) EXPECT_EQ(e.split, Split::kTrain);
}

}  // namespace
}  // namespace aida::preprocess
