// Integration tests of `aida generate` on a 300 m two-way road (24 s simulated): the files it writes are
// checked against an independent SUMO run of the same demand and against the readers of the pipeline.
#include "recorder/generator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "interaction/lanelet_map.h"
#include "interaction/track_csv.h"
#include "recorder/scenario_spec.h"
#include "sumo/sumo_session.h"
#include "test_util/synthetic_road.h"

namespace aida::recorder {
namespace {

namespace fs = std::filesystem;

// Track files hold 3 decimals: positions agree with SUMO within rounding.
constexpr double kCsvRounding_m = 0.0005 + 1e-9;

ScenarioSpec TinySpec() { return ReadScenarioSpec(testing::TestData("sumo_tiny/scenario.json")); }

GenerateResult RunTiny(const fs::path& out, std::uint64_t seed) {
  GenerateOptions o;
  o.out_dir = out;
  o.seed = seed;
  o.progress = false;
  return Generate(TinySpec(), o);
}

double DistanceToPolyline(const geometry::Point& p, const std::vector<geometry::Point>& line) {
  double best = 1e300;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const geometry::Point d = line[i] - line[i - 1];
    const double t = std::clamp((p - line[i - 1]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (line[i - 1] + t * d - p).norm());
  }
  return best;
}

class TinyGeneration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    result_ = new GenerateResult(RunTiny(dir_->path() / "a", 7));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete dir_;
  }
  static fs::path Root() { return dir_->path() / "a"; }
  static fs::path Tracks(int i) {
    char name[64];
    std::snprintf(name, sizeof name, "recorded_trackfiles/Tiny_Test/vehicle_tracks_%03d.csv", i);
    return Root() / name;
  }
  static testing::TempDir* dir_;
  static GenerateResult* result_;
};
testing::TempDir* TinyGeneration::dir_ = nullptr;
GenerateResult* TinyGeneration::result_ = nullptr;

TEST_F(TinyGeneration, WritesTheInteractionLayoutThatOurReadersLoad) {
  EXPECT_GT(result_->rows_recorded, 500);
  for (int i = 0; i < 2; ++i) {
    const interaction::TrackFile f = interaction::ReadTrackCsv(Tracks(i));
    EXPECT_GT(f.table.num_rows(), 100);
    EXPECT_EQ(f.table.track_id.front(), 1);
    EXPECT_TRUE(fs::exists(Root() / "recorded_trackfiles/Tiny_Test" / (std::string("drivers_00") + char('0' + i) + ".json")));
  }
  const interaction::LaneletMap map = interaction::ReadLaneletMap(Root() / "maps/Tiny_Test.osm");
  EXPECT_EQ(map.lanelets.size(), 5u);  // e1_0, e1_1, e2_0, e2_1, w1_0 (zero-length internal lanes skipped)
}

TEST_F(TinyGeneration, MapCentrelinesLieWithinOneCentimetreOfSumoLaneShapes) {
  const interaction::LaneletMap map = interaction::ReadLaneletMap(Root() / "maps/Tiny_Test.osm");
  const nlohmann::json groups = nlohmann::json::parse(ReadWholeFile(Root() / "maps/Tiny_Test.preprocess.json"));
  const auto& sumo_lane_of = groups["comment"]["lanelet_to_sumo_lane"];
  sumo::SumoSession session({"--net-file", testing::TestData("sumo_tiny/tiny.net.xml").string(), "--no-step-log", "true"});
  for (const interaction::Lanelet& l : map.lanelets) {
    const sumo::LaneGeometry lane = session.Lane(sumo_lane_of[std::to_string(l.id)].get<std::string>());
    for (const auto& p : l.centreline_m) EXPECT_LT(DistanceToPolyline(p, lane.shape_m), 0.01) << lane.id;
    // And the lanelet spans the lane's part inside the region [50, 250] m.
    EXPECT_NEAR(std::min(l.centreline_m.front().x(), l.centreline_m.back().x()), lane.id == "w1_0" || lane.id.rfind("e1", 0) == 0 ? 50.0 : 150.0, 0.01);
  }
}

// Replays the same route file in a second, independent SUMO run and compares every recorded row with the
// vehicle's SUMO state at the same time: centre = front bumper - L/2 (sin a, cos a) for SUMO angle a.
TEST_F(TinyGeneration, TrackPositionsEqualSumoPositionsAndOnlyTheRegionIsRecorded) {
  const ScenarioSpec spec = TinySpec();
  std::vector<std::string> args = sumo::PinnedSumoOptions(7);
  for (const std::string& a : {std::string("--net-file"), spec.net_file.string(), std::string("--route-files"),
                               (Root() / "sumo/Tiny_Test.rou.xml").string()}) {
    args.push_back(a);
  }
  args.insert(args.end(), spec.sumo_options.begin(), spec.sumo_options.end());
  // Expected rows per recording and frame: (sumo id -> centre).
  std::vector<std::map<int, std::map<std::string, geometry::Point>>> expected(2);
  {
    sumo::SumoSession session(args);
    std::vector<sumo::VehicleSnapshot> vehicles;
    const long warmup = std::lround(spec.warmup_s * 10), per = std::lround(spec.recording_s * 10);
    for (long step = 0; step < warmup + 2 * per; ++step) {
      session.Step();
      if (step < warmup) continue;
      session.Vehicles(vehicles);
      const int rec = static_cast<int>((step - warmup) / per);
      const int frame = static_cast<int>((step - warmup) % per) + 1;
      for (const auto& v : vehicles) {
        const double a = v.angle_deg * M_PI / 180.0;
        const geometry::Point centre = v.front_m - 0.5 * v.length_m * geometry::Point(std::sin(a), std::cos(a));
        if (centre.x() >= 50 && centre.x() <= 250 && std::abs(centre.y()) <= 10) expected[rec][frame][v.id] = centre;
      }
    }
  }
  for (int rec = 0; rec < 2; ++rec) {
    const interaction::TrackFile f = interaction::ReadTrackCsv(Tracks(rec));
    const nlohmann::json sidecar = nlohmann::json::parse(
        ReadWholeFile(Root() / "recorded_trackfiles/Tiny_Test" / (std::string("drivers_00") + char('0' + rec) + ".json")));
    std::map<int, std::string> sumo_of_track;
    for (const auto& t : sidecar["tracks"]) sumo_of_track[t["track_id"].get<int>()] = t["sumo_id"].get<std::string>();
    long rows_per_frame_total = 0;
    for (const auto& [frame, vehicles] : expected[rec]) rows_per_frame_total += static_cast<long>(vehicles.size());
    EXPECT_EQ(f.table.num_rows(), rows_per_frame_total) << "the region filter keeps exactly the vehicles inside";
    for (int r = 0; r < f.table.num_rows(); ++r) {
      const int frame = f.table.frame_id[r];
      EXPECT_EQ(f.table.timestamp_ms[r], 100LL * frame);
      const std::string& id = sumo_of_track.at(f.table.track_id[r]);
      const auto& at_frame = expected[rec][frame];
      const auto it = at_frame.find(id);
      ASSERT_NE(it, at_frame.end()) << id << " frame " << frame;
      EXPECT_NEAR(f.table.x_m[r], it->second.x(), kCsvRounding_m);
      EXPECT_NEAR(f.table.y_m[r], it->second.y(), kCsvRounding_m);
    }
  }
}

TEST_F(TinyGeneration, SidecarStatesTrueModelAndParameters) {
  const nlohmann::json sidecar = nlohmann::json::parse(ReadWholeFile(Root() / "recorded_trackfiles/Tiny_Test/drivers_000.json"));
  ASSERT_FALSE(sidecar["tracks"].empty());
  std::set<std::string> models;
  for (const auto& t : sidecar["tracks"]) {
    models.insert(t["car_follow_model"].get<std::string>());
    EXPECT_TRUE(t["parameters"].contains("length"));
  }
  EXPECT_GE(models.size(), 2u);
}

TEST_F(TinyGeneration, SameSeedGivesByteIdenticalFilesAndAnotherSeedDoesNot) {
  RunTiny(dir_->path() / "b", 7);
  RunTiny(dir_->path() / "c", 8);
  for (const std::string rel : {"maps/Tiny_Test.osm", "maps/Tiny_Test.preprocess.json", "sumo/Tiny_Test.rou.xml",
                                "recorded_trackfiles/Tiny_Test/vehicle_tracks_000.csv",
                                "recorded_trackfiles/Tiny_Test/vehicle_tracks_001.csv",
                                "recorded_trackfiles/Tiny_Test/drivers_001.json"}) {
    EXPECT_EQ(ReadWholeFile(dir_->path() / "a" / rel), ReadWholeFile(dir_->path() / "b" / rel)) << rel;
  }
  EXPECT_NE(ReadWholeFile(dir_->path() / "a/recorded_trackfiles/Tiny_Test/vehicle_tracks_000.csv"),
            ReadWholeFile(dir_->path() / "c/recorded_trackfiles/Tiny_Test/vehicle_tracks_000.csv"));
}

// Tracking noise: the same seed with and without it runs the same SUMO simulation, so the differences of the
// recorded positions are the noise itself. They have the stated sd and the AR(1) lag-one correlation
// exp(-0.1 s / correlation time), and a noisy track's velocities are the central differences of its positions.
TEST(TrackingNoise, HasTheStatedSdAndCorrelationAndDrivesTheVelocities) {
  testing::TempDir dir;
  GenerateOptions o;
  o.seed = 3;
  o.progress = false;
  o.out_dir = dir / "clean";
  Generate(TinySpec(), o);
  o.out_dir = dir / "noisy";
  o.noise = {0.2, 1.0};
  Generate(TinySpec(), o);
  double sum2 = 0, lag_product = 0, lag_norm = 0;
  long n = 0, pairs = 0;
  for (int recording = 0;; ++recording) {
    char name[96];
    std::snprintf(name, sizeof name, "recorded_trackfiles/Tiny_Test/vehicle_tracks_%03d.csv", recording);
    if (!fs::exists(dir / "clean" / name)) break;
    const interaction::TrackTable clean = interaction::ReadTrackCsv(dir / "clean" / name).table;
    const interaction::TrackTable noisy = interaction::ReadTrackCsv(dir / "noisy" / name).table;
    ASSERT_EQ(clean.num_rows(), noisy.num_rows());
    const auto same_track = [&](int i, int j) { return noisy.track_id[i] == noisy.track_id[j]; };
    for (int i = 0; i < clean.num_rows(); ++i) {
      // Both axes: x and y noise are independent draws of the same process.
      const double e[2] = {noisy.x_m[i] - clean.x_m[i], noisy.y_m[i] - clean.y_m[i]};
      for (double v : e) sum2 += v * v;
      n += 2;
      if (i == 0 || !same_track(i, i - 1)) continue;
      const double previous[2] = {noisy.x_m[i - 1] - clean.x_m[i - 1], noisy.y_m[i - 1] - clean.y_m[i - 1]};
      for (int k = 0; k < 2; ++k) {
        lag_product += e[k] * previous[k];
        lag_norm += previous[k] * previous[k];
      }
      pairs += 2;
      if (i + 1 < clean.num_rows() && same_track(i, i + 1)) {
        EXPECT_NEAR(noisy.vx_mps[i], (noisy.x_m[i + 1] - noisy.x_m[i - 1]) / 0.2, 0.011) << i;  // 3-decimal positions
      }
    }
  }
  ASSERT_GT(pairs, 2000);
  std::printf("tracking noise: sd %.3f m, lag-1 correlation %.3f over %ld pairs\n", std::sqrt(sum2 / n), lag_product / lag_norm, pairs);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.2, 0.03);
  EXPECT_NEAR(lag_product / lag_norm, std::exp(-0.1 / 1.0), 0.03);
}

TEST(GeneratorErrors, MissingNetFileIsAnInputError) {
  ScenarioSpec spec = TinySpec();
  spec.net_file = "/nonexistent/net.xml";
  testing::TempDir dir;
  GenerateOptions o;
  o.out_dir = dir.path();
  o.progress = false;
  EXPECT_THROW(Generate(spec, o), InputError);
}

}  // namespace
}  // namespace aida::recorder
