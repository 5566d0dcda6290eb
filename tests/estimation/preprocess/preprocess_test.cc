#include "preprocess/preprocess.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "features/car_following_features.h"
#include "interaction/lanelet_map.h"
#include "test_util/synthetic_road.h"

namespace aida::preprocess {
namespace {

using testing::Constant;
using testing::LaneCentreY;
using testing::Linear;
using testing::ScriptedVehicle;

// Runs preprocessing on scripted vehicles on a straight road (all lanelets in group "dense").
struct Scene {
  explicit Scene(std::vector<ScriptedVehicle> vehicles, int num_lanes = 2, double length_m = 400.0,
                 PreprocessOptions opts = Options()) {
    testing::WriteStraightRoad(dir / "road.osm", num_lanes, length_m, 2);
    network = std::make_unique<LaneNetwork>(interaction::ReadLaneletMap(dir / "road.osm"));
    std::set<long> ids;
    for (const auto& l : network->map().lanelets) ids.insert(l.id);
    const std::string csv = interaction::FormatTrackCsv(testing::RowsOf(vehicles), 6);
    recordings.push_back({"synthetic/vehicle_tracks_000", interaction::ParseTrackCsv(csv, "synthetic.csv")});
    result = Preprocess(*network, AllLaneletsDense("synthetic", ids), recordings, opts);
  }
  static PreprocessOptions Options() {
    PreprocessOptions o;
    o.progress = false;
    return o;
  }
  std::vector<const Episode*> EpisodesOf(int track) const {
    std::vector<const Episode*> out;
    for (const Episode& e : result.dataset.episodes) {
      if (e.track_id == track) out.push_back(&e);
    }
    return out;
  }
  long Dropped(const char* reason) const { return result.summary["frames_dropped"][reason].get<long>(); }

  testing::TempDir dir;
  std::unique_ptr<LaneNetwork> network;
  std::vector<Recording> recordings;
  PreprocessResult result;
};

ScriptedVehicle Vehicle(int id, std::function<double(double)> x, double y, int frames = 100, int first = 1) {
  ScriptedVehicle v;
  v.track_id = id;
  v.first_frame = first;
  v.num_frames = frames;
  v.x_m = std::move(x);
  v.y_m = Constant(y);
  return v;
}

TEST(Preprocess, ApproachingLeadHasHandComputedFeatures) {
  // Ego at 12 m/s from x = 0, lead (4 m long, 1.8 m wide) at 10 m/s from x = 30: gap = 26 - 2 t.
  const Scene scene({Vehicle(1, Linear(0, 12), LaneCentreY(0)), Vehicle(2, Linear(30, 10), LaneCentreY(0))});
  const auto episodes = scene.EpisodesOf(1);
  ASSERT_EQ(episodes.size(), 1u);
  const Episode& e = *episodes[0];
  EXPECT_EQ(e.num_steps(), 100);
  EXPECT_EQ(e.lead_track_id, 2);
  EXPECT_EQ(e.group, "dense");
  EXPECT_EQ(e.split, Split::kTrain);  // ceil(0.7 * 1) = 1 train episode
  for (int t = 0; t < e.num_steps(); t += 9) {
    const double time = 0.1 * t;
    EXPECT_NEAR(e.steps(t, kGap), 26.0 - 2.0 * time, 1e-5);
    EXPECT_NEAR(e.steps(t, kRelSpeed), -2.0, 1e-5);
    EXPECT_NEAR(e.steps(t, kSpeed), 12.0, 1e-5);
    EXPECT_NEAR(e.steps(t, kAccel), 0.0, 1e-4);
    const double x = 26.0 - 2.0 * time, w = 1.8;
    EXPECT_NEAR(e.steps(t, kTauInv), (w * -2.0 / (x * x + w * w / 4)) / (2 * std::atan(w / (2 * x))), 1e-5);
    EXPECT_NEAR(e.steps(t, kEgoD), 0.0, 1e-6);
    EXPECT_EQ(e.steps(t, kTimeMs), 100.0 * (t + 1));
  }
  EXPECT_EQ(scene.Dropped("no_lead"), 100);  // the lead itself follows nobody
  EXPECT_EQ(scene.result.summary["frames_kept"].get<long>(), 100);
}

TEST(Preprocess, OpeningGapHasPositiveLooming) {
  const Scene scene({Vehicle(1, Linear(0, 10), LaneCentreY(1)), Vehicle(2, Linear(20, 11), LaneCentreY(1))});
  const auto episodes = scene.EpisodesOf(1);
  ASSERT_EQ(episodes.size(), 1u);
  EXPECT_NEAR(episodes[0]->steps(50, kRelSpeed), 1.0, 1e-5);
  EXPECT_GT(episodes[0]->steps(50, kTauInv), 0.0);
  EXPECT_NEAR(episodes[0]->steps(50, kGap), 16.0 + 0.1 * 50, 1e-5);
}

TEST(Preprocess, NoLeadGivesNoEpisodeAndCountsTheReason) {
  const Scene scene({Vehicle(1, Linear(0, 10), LaneCentreY(0)), Vehicle(2, Linear(20, 10), LaneCentreY(1))});
  EXPECT_TRUE(scene.result.dataset.episodes.empty());
  EXPECT_EQ(scene.Dropped("no_lead"), 200);
}

TEST(Preprocess, LeadBeyondSixtyMetresIsNotCarFollowing) {
  const Scene scene({Vehicle(1, Linear(0, 10), LaneCentreY(0)), Vehicle(2, Linear(70, 10), LaneCentreY(0))});
  EXPECT_TRUE(scene.result.dataset.episodes.empty());
  EXPECT_EQ(scene.Dropped("lead_beyond_range"), 100);
}

TEST(Preprocess, ConstantAccelerationLabelIsExact) {
  // x = 5 t + t^2 / 2: central differences of a linear speed are exact, also one-sided at the ends.
  const Scene scene({Vehicle(1, [](double t) { return 5 * t + 0.5 * t * t; }, LaneCentreY(0)),
                     Vehicle(2, [](double t) { return 30 + 5 * t + 0.5 * t * t; }, LaneCentreY(0))});
  const auto episodes = scene.EpisodesOf(1);
  ASSERT_EQ(episodes.size(), 1u);
  for (int t = 0; t < episodes[0]->num_steps(); ++t) EXPECT_NEAR(episodes[0]->steps(t, kAccel), 1.0, 1e-4);
}

TEST(Preprocess, LaneChangeSplitsEpisodes) {
  // The ego moves from lane 0 to lane 1 between t = 4.95 s and 6.95 s; each lane has a lead.
  ScriptedVehicle ego = Vehicle(1, Linear(0, 12), 0, 150);
  ego.y_m = [](double t) {
    const double f = std::clamp((t - 4.95) / 2.0, 0.0, 1.0);
    return LaneCentreY(0) + f * (LaneCentreY(1) - LaneCentreY(0));
  };
  PreprocessOptions opts = Scene::Options();
  opts.merge_filter = false;
  const Scene scene({ego, Vehicle(2, Linear(30, 12), LaneCentreY(0), 150), Vehicle(3, Linear(40, 12), LaneCentreY(1), 150)},
                    2, 400, opts);
  const auto episodes = scene.EpisodesOf(1);
  ASSERT_EQ(episodes.size(), 2u);
  EXPECT_EQ(episodes[0]->lead_track_id, 2);
  EXPECT_EQ(episodes[1]->lead_track_id, 3);
  EXPECT_NE(episodes[0]->lane, episodes[1]->lane);
  EXPECT_EQ(episodes[0]->num_steps() + episodes[1]->num_steps(), 150);
  EXPECT_EQ(episodes[0]->num_steps(), 60);  // the centre crosses the lane line at t = 5.95 s
  EXPECT_EQ(scene.result.summary["lane_changes"].get<long>(), 1);
}

TEST(Preprocess, LeadChangeSplitsEpisodes) {
  // Lead 2 leaves the recording after 6 s; lead 3, further ahead, becomes the lead.
  const Scene scene({Vehicle(1, Linear(0, 10), LaneCentreY(0), 150), Vehicle(2, Linear(20, 10), LaneCentreY(0), 60),
                     Vehicle(3, Linear(60, 10), LaneCentreY(0), 150)});
  const auto episodes = scene.EpisodesOf(1);
  ASSERT_EQ(episodes.size(), 2u);
  EXPECT_EQ(episodes[0]->lead_track_id, 2);
  EXPECT_EQ(episodes[0]->num_steps(), 60);
  EXPECT_EQ(episodes[1]->lead_track_id, 3);
  EXPECT_EQ(episodes[1]->num_steps(), 90);
  EXPECT_NEAR(episodes[1]->steps(0, kGap), 56.0, 1e-5);
  EXPECT_EQ(scene.result.summary["lead_changes"].get<long>(), 1);
}

TEST(Preprocess, TrackGapSplitsEpisodes) {
  // Track 1 is missing frames 61-64: two segments, two episodes, no interpolation across the gap.
  ScriptedVehicle first = Vehicle(1, Linear(0, 10), LaneCentreY(0), 60);
  ScriptedVehicle second = Vehicle(1, [](double t) { return 64 * 1.0 + 10 * t; }, LaneCentreY(0), 80, 65);
  const Scene scene({first, second, Vehicle(2, Linear(30, 10), LaneCentreY(0), 150)});
  const auto episodes = scene.EpisodesOf(1);
  ASSERT_EQ(episodes.size(), 2u);
  EXPECT_EQ(episodes[0]->num_steps(), 60);
  EXPECT_EQ(episodes[1]->num_steps(), 80);
  EXPECT_EQ(episodes[1]->track_segment, 1);
  EXPECT_EQ(scene.result.summary["track_gaps"].get<long>(), 1);
}

// A platoon of 11 cars gives 10 episodes of 10 s.
std::vector<ScriptedVehicle> Platoon() {
  std::vector<ScriptedVehicle> cars;
  for (int i = 0; i < 11; ++i) cars.push_back(Vehicle(i + 1, Linear(25.0 * i, 8), LaneCentreY(0)));
  return cars;
}

TEST(Preprocess, SplitIsReproducibleForASeedAndChangesWithIt) {
  auto splits = [](std::uint64_t seed) {
    PreprocessOptions opts = Scene::Options();
    opts.seed = seed;
    const Scene scene(Platoon(), 1, 600, opts);
    std::vector<int> train;
    for (const Episode& e : scene.result.dataset.episodes) {
      if (e.split == Split::kTrain) train.push_back(e.track_id);
    }
    std::sort(train.begin(), train.end());
    EXPECT_EQ(scene.result.dataset.episodes.size(), 10u);
    return train;
  };
  const auto a = splits(1), b = splits(1), c = splits(2);
  EXPECT_EQ(a.size(), 7u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Preprocess, EpisodesOfOneTrackAreOnOneSideOfTheSplitWhateverTheSeed) {
  // Every other car of an 8-car platoon leaves after 6 s, so its follower loses its lead and follows the next one ahead: two episodes per
  // track (lead change). Over seeds, a track's episodes never straddle the split; the summary counts vehicles.
  std::vector<ScriptedVehicle> cars;
  for (int i = 0; i < 8; ++i) cars.push_back(Vehicle(i + 1, Linear(25.0 * i, 10), LaneCentreY(0), i % 2 == 1 ? 60 : 250));
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    PreprocessOptions opts = Scene::Options();
    opts.seed = seed;
    opts.min_split_test_steps = 50;
    const Scene scene(cars, 1, 1200, opts);
    std::map<int, std::set<Split>> sides;
    for (const Episode& e : scene.result.dataset.episodes) sides[e.track_id].insert(e.split);
    EXPECT_EQ(scene.EpisodesOf(1).size(), 2u);
    for (const auto& [track, s] : sides) EXPECT_EQ(s.size(), 1u) << "seed " << seed << " track " << track;
    const auto& split = scene.result.summary["split"];
    EXPECT_EQ(split["train"]["vehicles"].get<long>() + split["test"]["vehicles"].get<long>(), static_cast<long>(sides.size()));
    EXPECT_EQ(split["train"]["episodes"].get<long>() + split["test"]["episodes"].get<long>(),
              static_cast<long>(scene.result.dataset.episodes.size()));
  }
}

TEST(Preprocess, ShortTestEpisodesAreDroppedButShortTrainEpisodesKept) {
  // 7 s episodes: train keeps them (>= 5 s), test needs 10 s.
  std::vector<ScriptedVehicle> cars;
  for (int i = 0; i < 11; ++i) cars.push_back(Vehicle(i + 1, Linear(25.0 * i, 8), LaneCentreY(0), 70));
  const Scene scene(cars, 1, 600);
  for (const Episode& e : scene.result.dataset.episodes) EXPECT_EQ(e.split, Split::kTrain);
  EXPECT_EQ(scene.result.dataset.episodes.size(), 7u);
  EXPECT_EQ(scene.Dropped("test_episode_too_short"), 3 * 70);
}

TEST(Preprocess, MergeFilterRemovesMergingFramesAtEpisodeHeads) {
  // Cars 1..8 follow steadily in lane 0. Cars 11..16 start in lane 1 and merge into lane 0 between two
  // steady cars; their lane-0 episodes start with |d| > 1.2 m and must lose those frames.
  std::vector<ScriptedVehicle> cars;
  for (int i = 0; i < 8; ++i) cars.push_back(Vehicle(i + 1, Linear(40.0 * i, 10), LaneCentreY(0), 200));
  for (int k = 0; k < 6; ++k) {
    ScriptedVehicle m = Vehicle(11 + k, Linear(40.0 * k + 20.0, 10), 0, 200);
    const double start = 3.0 + 0.5 * k;
    m.y_m = [start](double t) {
      const double f = std::clamp((t - start) / 4.0, 0.0, 1.0);
      const double smooth = f * f * (3 - 2 * f);
      return LaneCentreY(1) + smooth * (LaneCentreY(0) - LaneCentreY(1));
    };
    cars.push_back(m);
  }
  const Scene scene(cars, 2, 600);
  EXPECT_TRUE(scene.result.summary["merge_classifier"]["fitted"].get<bool>());
  EXPECT_GT(scene.Dropped("merge_classifier"), 0);
  for (int k = 0; k < 6; ++k) {
    for (const Episode* e : scene.EpisodesOf(11 + k)) {
      if (scene.result.dataset.lanes[e->lane].lanelet_ids.front() / 1000 == 1) {
        EXPECT_LT(std::abs(e->steps(0, kEgoD)), 1.2) << "merging car " << 11 + k;
      }
    }
  }
  // The steady followers keep their whole 20 s.
  for (int i = 1; i < 8; ++i) {
    long steps = 0;
    for (const Episode* e : scene.EpisodesOf(i)) steps += e->num_steps();
    EXPECT_GT(steps, 0);
  }
}

TEST(Preprocess, DevkitSampleLoadsMatchesBothLanesAndHasNoEpisodes) {
  LaneNetwork network(interaction::ReadLaneletMap(testing::TestData("interaction-devkit-sample/TestScenarioForScripts.osm")));
  ASSERT_EQ(network.lanes().size(), 2u);
  std::vector<Recording> recs = {
      {"sample/vehicle_tracks_000", interaction::ReadTrackCsv(testing::TestData("interaction-devkit-sample/vehicle_tracks_000.csv"))}};
  PreprocessOptions opts;
  opts.progress = false;
  const PreprocessResult r = Preprocess(network, AllLaneletsDense("sample", {20, 21}), recs, opts);
  EXPECT_TRUE(r.dataset.episodes.empty());
  EXPECT_EQ(r.summary["frames_by_lane"]["20"].get<long>(), 100);
  EXPECT_EQ(r.summary["frames_by_lane"]["21"].get<long>(), 70);
  EXPECT_EQ(r.summary["frames_dropped"]["no_lead"].get<long>(), 170);
}

TEST(LaneNetwork, ChainsLaneletsBySuccessor) {
  testing::TempDir dir;
  testing::WriteStraightRoad(dir / "road.osm", 3, 300.0, 3);
  LaneNetwork network(interaction::ReadLaneletMap(dir / "road.osm"));
  ASSERT_EQ(network.lanes().size(), 3u);
  for (const Lane& lane : network.lanes()) {
    EXPECT_EQ(lane.lanelets.size(), 3u);
    EXPECT_NEAR(lane.path.length_m(), 300.0, 1e-6);
  }
  EXPECT_EQ(network.lanes()[0].id, "1000-1001-1002");
}

}  // namespace
}  // namespace aida::preprocess
