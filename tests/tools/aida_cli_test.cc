// End-to-end checks of the `aida` program: exit codes, error messages and outputs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <fmt/core.h>
#include <signal.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "core/atomic_file.h"
#include "core/csv_table.h"
#include "core/json_file.h"
#include "model_io/model_file.h"
#include "test_util/run_program.h"
#include "test_util/synthetic_road.h"

namespace aida {
namespace {

using ::testing::HasSubstr;

using testing::RunResult;

RunResult RunAida(const std::string& args) { return testing::RunProgram(AIDA_BINARY, args); }

TEST(AidaCli, HelpOnEverySubcommand) {
  EXPECT_EQ(RunAida("--help").exit_code, 0);
  const RunResult r = RunAida("preprocess --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--interaction-root"));
}

TEST(AidaCli, MissingSubcommandIsUsageError) { EXPECT_EQ(RunAida("").exit_code, 2); }

TEST(AidaCli, PreprocessDevkitSampleReportsZeroEpisodes) {
  testing::TempDir dir;
  const std::string sample = testing::TestData("interaction-devkit-sample").string();
  const RunResult r = RunAida("preprocess -q --map " + sample + "/TestScenarioForScripts.osm --tracks " + sample +
                          " --out " + (dir / "d.aidads").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("no episodes"));
  EXPECT_THAT(r.output, HasSubstr("no_lead 170"));
  EXPECT_THAT(ReadWholeFile(dir / "d.aidads.summary.json"), HasSubstr("\"no_lead\": 170"));
}

TEST(AidaCli, BadCsvFailsWithFileLineFieldAndWritesNothing) {
  testing::TempDir dir;
  const std::string sample = testing::TestData("interaction-devkit-sample").string();
  std::ofstream(dir / "vehicle_tracks_000.csv") << "track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n"
                                                 << "1,1,100,car,1,2,3,4,0,4,1.8\n1,2,200,car,1,inf,3,4,0,4,1.8\n";
  const RunResult r = RunAida("preprocess -q --map " + sample + "/TestScenarioForScripts.osm --tracks " + dir.path().string() +
                          " --out " + (dir / "d.aidads").string());
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("vehicle_tracks_000.csv:3: field 'y': value must be finite"));
  EXPECT_FALSE(std::filesystem::exists(dir / "d.aidads"));
  EXPECT_FALSE(std::filesystem::exists(dir / "d.aidads.summary.json"));
}

TEST(AidaCli, PreprocessSmoothsWhenAskedAndRefusesAnUnknownSmoother) {
  testing::TempDir dir;
  testing::WriteFollowingScene(dir.path());
  const std::string d = dir.path().string();
  RunResult r = RunAida("preprocess -q --smooth sema:0.5 --map " + d + "/road.osm --tracks " + d + "/vehicle_tracks_000.csv --out " + d +
                        "/ds.aidads");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("smoothing sema:0.5"));
  const nlohmann::json summary = ReadJsonFile(dir / "ds.aidads.summary.json");
  EXPECT_EQ(summary["smoothing"]["method"], "sema:0.5");
  EXPECT_TRUE(summary["smoothing"]["before"].contains("share_abs_accel_above_3_mps2"));
  r = RunAida("preprocess -q --smooth gauss:1 --map " + d + "/road.osm --tracks " + d + "/vehicle_tracks_000.csv --out " + d + "/bad.aidads");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("--smooth"));
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.aidads"));
}

// NGSIM (original form) -> INTERACTION layout -> the unchanged preprocessing: a platoon of five cars in lane 2
// of a two-lane road for 20 s; every follower becomes a car-following episode.
TEST(AidaCli, ConvertedNgsimRunsThroughPreprocessing) {
  testing::TempDir dir;
  std::ofstream ngsim(dir / "trajectories-0400-0415.txt");
  for (int v = 1; v <= 5; ++v) {
    for (int f = 1; f <= 200; ++f) {
      const double local_y_ft = 500.0 - 60.0 * v + 3.0 * f;
      ngsim << v << " " << f << " 200 0 18.0 " << local_y_ft << " 0 0 15.0 6.0 2 30 0 2 " << (v > 1 ? v - 1 : 0) << " 0 0 0\n";
    }
  }
  for (int f = 1; f <= 200; ++f) ngsim << 9 << " " << f << " 200 0 6.0 " << 100.0 + 2.0 * f << " 0 0 15.0 6.0 2 20 0 1 0 0 0 0\n";
  ngsim.close();
  const std::string d = dir.path().string();
  RunResult r = RunAida("convert ngsim --input " + d + "/trajectories-0400-0415.txt --out " + d + "/root");
  EXPECT_TRUE(std::filesystem::exists(dir / "root/recorded_trackfiles/NGSIM_NGSIM/leads_vehicle_tracks_000.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("6 vehicle ids -> 6 tracks"));
  EXPECT_TRUE(std::filesystem::exists(dir / "root/maps/NGSIM_NGSIM.osm"));
  r = RunAida("preprocess --interaction-root " + d + "/root --scenario NGSIM_NGSIM --config " + d +
              "/root/maps/NGSIM_NGSIM.preprocess.json --out " + d + "/ngsim.aidads");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json summary = ReadJsonFile(dir / "ngsim.aidads.summary.json");
  EXPECT_EQ(summary["episodes"].get<long>(), 4) << summary.dump(1);
  // NGSIM's Preceding (vehicle v follows v - 1) agrees with our lead detection on every kept frame.
  EXPECT_EQ(summary["recorded_lead_agreement"]["agreement"].get<double>(), 1.0) << summary.dump(1);
  EXPECT_GT(summary["recorded_lead_agreement"]["frames_compared"].get<long>(), 400);
  EXPECT_THAT(r.output, HasSubstr("lead detection against the recording's own leads: 100.0 %"));
  r = RunAida("convert ngsim --input " + d + "/missing.txt --out " + d + "/root2");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(std::filesystem::exists(dir / "root2"));
}

// highD (25 Hz, both carriageways) -> INTERACTION layout at 10 Hz -> the unchanged preprocessing: a platoon of
// three cars travelling +x on the lower carriageway and two trucks travelling -x on the upper one, 20 s each;
// every follower becomes a car-following episode, and highD's precedingId agrees with our leads.
TEST(AidaCli, ConvertedHighdRunsThroughPreprocessingInBothDirections) {
  testing::TempDir dir;
  std::ofstream(dir / "03_recordingMeta.csv") << "id,frameRate,locationId,upperLaneMarkings,lowerLaneMarkings\n"
                                                  "3,25,1,8.0;12.0;16.0,21.0;25.0;29.0\n";
  std::ofstream(dir / "03_tracksMeta.csv") << "id,width,height,class,drivingDirection\n1,4.5,1.9,Car,2\n2,4.5,1.9,Car,2\n3,4.5,1.9,Car,2\n"
                                              "4,12.0,2.5,Truck,1\n5,12.0,2.5,Truck,1\n";
  std::ofstream tracks(dir / "03_tracks.csv");
  tracks << "frame,id,x,y,width,height,xVelocity,yVelocity,precedingId,laneId\n";
  for (int id = 1; id <= 5; ++id) {
    const bool lower = id <= 3;
    for (int f = 1; f <= 500; ++f) {
      const double t = (f - 1) / 25.0;
      const double x = lower ? 100.0 - 30.0 * id + 20.0 * t : 380.0 + 40.0 * (id - 4) - 15.0 * t;
      const int preceding = lower ? (id > 1 ? id - 1 : 0) : (id == 5 ? 4 : 0);
      tracks << f << ',' << id << ',' << x << ',' << (lower ? 26.05 : 12.75) << ',' << (lower ? 4.5 : 12.0) << ',' << (lower ? 1.9 : 2.5) << ','
             << (lower ? 20.0 : -15.0) << ",0," << preceding << ",3\n";
    }
  }
  tracks.close();
  const std::string d = dir.path().string();
  RunResult r = RunAida("convert highd --input " + d + "/03_tracks.csv --out " + d + "/root");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("5 vehicle ids -> 5 tracks"));
  r = RunAida("preprocess --interaction-root " + d + "/root --scenario HIGHD_03 --config " + d + "/root/maps/HIGHD_03.preprocess.json --out " + d +
              "/highd.aidads");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json summary = ReadJsonFile(dir / "highd.aidads.summary.json");
  EXPECT_EQ(summary["episodes"].get<long>(), 3) << summary.dump(1);
  EXPECT_EQ(summary["recorded_lead_agreement"]["agreement"].get<double>(), 1.0) << summary.dump(1);
  // A missing companion file is named; nothing is written.
  std::filesystem::remove(dir / "03_tracksMeta.csv");
  r = RunAida("convert highd --input " + d + "/03_tracks.csv --out " + d + "/root2");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("03_tracksMeta.csv: cannot open"));
  EXPECT_FALSE(std::filesystem::exists(dir / "root2"));
}

// Both IDM fits in one report: the paper's one-step fit and the closed-loop calibration (idm-trajectory).
TEST(AidaCli, PaperReportsBothIdmFits) {
  testing::TempDir dir;
  testing::WriteFollowingScene(dir.path());
  const std::string d = dir.path().string();
  RunResult r = RunAida("preprocess -q --map " + d + "/road.osm --tracks " + d + "/vehicle_tracks_000.csv --out " + d + "/ds.aidads");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunAida("paper -q --quick --seeds 2 --epochs 3 --episodes 4 --samples 5 --models idm,idm-trajectory,aida --data " + d + "/ds.aidads --out " + d +
              "/paper");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string report = ReadWholeFile(dir / "paper/report.md");
  EXPECT_THAT(report, HasSubstr("| parameter | IDM | IDM traj. | paper |"));
  EXPECT_THAT(report, HasSubstr("IDM closed-loop calibration"));
  const CsvTable idm = CsvTable::Read(dir / "paper/idm_parameters.csv");
  ASSERT_EQ(idm.num_rows(), 4u);
  EXPECT_EQ(idm.Text(2, idm.Column("model")), "idm-trajectory");
  EXPECT_EQ(model_io::ReadModelFile(dir / "paper/runs/idm-trajectory/seed0/idm-trajectory-seed0.json").training["fit"], "trajectory");
}

TEST(AidaCli, MissingMapFailsWithItsPath) {
  testing::TempDir dir;
  const RunResult r = RunAida("preprocess -q --map /nonexistent/map.osm --tracks /nonexistent --out " + (dir / "d").string());
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("/nonexistent/map.osm"));
}

}  // namespace
}  // namespace aida

namespace aida {
namespace {

// The scripted following scene preprocessed (ds.aidads) with a K = 3 discretisation (disc.json) in `dir`.
void PrepareFollowingDataset(const testing::TempDir& dir) {
  testing::WriteFollowingScene(dir.path());
  const std::string d = dir.path().string();
  RunResult r = RunAida("preprocess -q --map " + d + "/road.osm --tracks " + d + "/vehicle_tracks_000.csv --out " + d + "/ds.aidads");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunAida("discretise --data " + d + "/ds.aidads --k 3 --out " + d + "/disc.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

// `aida discretise`: labels by the nearest mean unless --label most-probable; the rule is written, printed
// and carried into a trained model; an unknown rule is a usage error.
TEST(AidaCli, DiscretisesWithTheNearestMeanLabelRuleByDefault) {
  testing::TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_NO_FATAL_FAILURE(PrepareFollowingDataset(dir));
  RunResult r = RunAida("discretise --label most-probable --data " + d + "/ds.aidads --k 3 --out " + d + "/most.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("labels by most_probable"));
  EXPECT_EQ(ReadJsonFile(dir / "most.json")["label_rule"], "most_probable");
  EXPECT_EQ(ReadJsonFile(dir / "disc.json")["label_rule"], "nearest_mean");
  EXPECT_NE(ReadJsonFile(dir / "most.json")["id"], ReadJsonFile(dir / "disc.json")["id"]);
  r = RunAida("train -q --model bc-mlp --epochs 2 --data " + d + "/ds.aidads --discretisation " + d + "/disc.json --out " + d + "/mlp.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(model_io::ReadModelFile(dir / "mlp.json").discretisation.label_rule, models::ActionLabelRule::kNearestMean);
  r = RunAida("discretise --label midpoint --data " + d + "/ds.aidads --k 3 --out " + d + "/bad.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.json"));
}

TEST(AidaCli, TrainsAndInspectsAidaEndToEnd) {
  testing::TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_NO_FATAL_FAILURE(PrepareFollowingDataset(dir));
  RunResult r;
  r = RunAida("train -q --model aida --states 4 --horizon 5 --epochs 3 --data " + d + "/ds.aidads --discretisation " + d +
              "/disc.json --out " + d + "/aida.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("S = 4, A = 3, H = 5"));
  r = RunAida("inspect --samples 10 --model " + d + "/aida.json --data " + d + "/ds.aidads --out " + d + "/inspect");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string samples = ReadWholeFile(dir / "inspect/observation_samples.csv");
  EXPECT_EQ(std::count(samples.begin(), samples.end(), '\n'), 1 + 4 * 10);
  EXPECT_THAT(ReadWholeFile(dir / "inspect/model_summary.json"), HasSubstr("preferred_observation"));
  EXPECT_THAT(ReadWholeFile(dir / "inspect/beliefs.csv"), HasSubstr("b3,pi0,pi1,pi2"));

  // Inspecting a model that is not AIDA is a clear input error, and nothing is written.
  r = RunAida("train -q --model idm --data " + d + "/ds.aidads --discretisation " + d + "/disc.json --out " + d + "/idm.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // Offline evaluation of both models: a summary row per model and group, and the machine-readable files.
  r = RunAida("evaluate offline -q --data " + d + "/ds.aidads --model " + d + "/aida.json --model " + d + "/idm.json --out " + d + "/eval");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("MAE IQM"));
  EXPECT_THAT(ReadWholeFile(dir / "eval/offline.json"), HasSubstr("\"mae_iqm_mps2\""));
  EXPECT_THAT(ReadWholeFile(dir / "eval/offline_episodes.csv"), HasSubstr("idm,dense,"));
  EXPECT_THAT(ReadWholeFile(dir / "eval/offline_traces.csv"), HasSubstr("aida,dense,"));
  r = RunAida("evaluate online --episodes 4 --data " + d + "/ds.aidads --model " + d + "/aida.json --model " + d + "/idm.json --out " + d + "/eval");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("collisions %"));
  EXPECT_THAT(ReadWholeFile(dir / "eval/online.json"), HasSubstr("\"ade_iqm_m\""));
  EXPECT_THAT(ReadWholeFile(dir / "eval/online_episodes.csv"), HasSubstr(",completed"));
  EXPECT_THAT(ReadWholeFile(dir / "eval/online_ade_over_time.csv"), HasSubstr("idm,dense,0.0,0,"));
  r = RunAida("evaluate offline -q --data " + d + "/ds.aidads --model " + d + "/missing.json --out " + d + "/eval-missing");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("missing.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "eval-missing"));

  r = RunAida("inspect --model " + d + "/idm.json --data " + d + "/ds.aidads --out " + d + "/inspect-idm");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("needs an AIDA model"));
  EXPECT_FALSE(std::filesystem::exists(dir / "inspect-idm"));

  // The near-crash edit: an edited model with three near-crash states (bands of closing speed), a close-gap
  // state (--data: the training gaps' 0.1 % quantile), an opening state and an emergency brake, its report,
  // and the edited model runs through evaluation like any other.
  r = RunAida("edit --grid 8 --model " + d + "/aida.json --data " + d + "/ds.aidads --out " + d + "/edited/aida-edited.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("4 learned states + near-crash states 4-6 + close-gap state 7 + opening state 8"));
  const model_io::ModelFile edited = model_io::ReadModelFile(dir / "edited/aida-edited.json");
  EXPECT_EQ(edited.hyperparameters["num_states"], 9);
  EXPECT_EQ(edited.discretisation.mixture.num_components(), 4);
  EXPECT_DOUBLE_EQ(edited.discretisation.mixture.means[0], -7.0);
  const nlohmann::json report = ReadJsonFile(dir / "edited/aida-edited_edit/edit.json");
  EXPECT_EQ(report["near_crash_bands"].size(), 3u);
  EXPECT_GT(report["close_gap"]["gap_m"].get<double>(), 0.0);
  EXPECT_EQ(report["learned"]["learned_parameters_changed"], 0);
  EXPECT_GT(report["near_crash_grid"]["harder_braking_points"].get<int>(), 0);
  EXPECT_EQ(report["opening"]["state"], 8);
  EXPECT_EQ(report["opening"]["response"], "accelerate");
  EXPECT_GT(report["opening"]["escape_probability_per_action"].back().get<double>(), 0.1);  // the strongest acceleration leaves s_o
  EXPECT_LT(report["opening"]["escape_probability_per_action"].front().get<double>(), 1e-9);  // braking does not
  EXPECT_GT(report["opening"]["grid_points"].get<int>(), 0);
  EXPECT_THAT(ReadWholeFile(dir / "edited/aida-edited_edit/policy_grid.csv"), HasSubstr(",3,"));  // the opening grid's rows
  r = RunAida("edit --grid 8 --no-opening --model " + d + "/aida.json --data " + d + "/ds.aidads --out " + d + "/edited-no-opening/m.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(model_io::ReadModelFile(dir / "edited-no-opening/m.json").hyperparameters["num_states"], 8);
  EXPECT_THAT(r.output, HasSubstr("no opening state (--no-opening)"));
  r = RunAida("edit --grid 8 --opening-response learned --model " + d + "/aida.json --data " + d + "/ds.aidads --out " + d +
              "/edited-learned-opening/m.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("opening state 8 (learned)"));
  EXPECT_EQ(ReadJsonFile(dir / "edited-learned-opening/m_edit/edit.json")["opening"]["response"], "learned");
  EXPECT_TRUE(std::filesystem::exists(dir / "edited/aida-edited_edit/policy_grid.png"));
  EXPECT_THAT(ReadWholeFile(dir / "edited/aida-edited_edit/policy_grid.csv"), HasSubstr("expected_accel_after_mps2"));
  r = RunAida("evaluate online --episodes 4 --data " + d + "/ds.aidads --model " + d + "/edited/aida-edited.json --out " + d + "/eval-edited");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Editing what cannot be edited is an input error that writes nothing.
  r = RunAida("edit --model " + d + "/idm.json --out " + d + "/edit-idm/idm-edited.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("needs an AIDA model"));
  EXPECT_FALSE(std::filesystem::exists(dir / "edit-idm"));
  r = RunAida("edit --model " + d + "/aida.json --out " + d + "/aida.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("would overwrite"));
  r = RunAida("edit --max-ttc -1 --model " + d + "/aida.json --out " + d + "/edit-bad/x.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--max-ttc"));
  for (const std::string bad : {"--close-gap -1", "--close-gap 2m", "--bands 0", "--opening-response sideways"}) {
    r = RunAida("edit " + bad + " --model " + d + "/aida.json --out " + d + "/edit-bad/x.json");
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_THAT(r.output, HasSubstr(bad.substr(0, bad.find(' ')))) << bad << ": " << r.output;
  }
  r = RunAida("edit --trigger distance --model " + d + "/aida.json --out " + d + "/edit-bad/x.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--trigger"));
  // Editing by demonstration fine-tunes on the training episodes: without --data it is refused.
  r = RunAida("edit --method demonstration --model " + d + "/aida.json --out " + d + "/edit-bad/x.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("--data"));
  r = RunAida("edit --method demonstration --demo-epochs 0 --model " + d + "/aida.json --data " + d + "/ds.aidads --out " + d + "/edit-bad/x.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--demo-epochs"));
  EXPECT_FALSE(std::filesystem::exists(dir / "edit-bad"));
  // By demonstration: the same added states, the learned parameters kept, what was tuned in the report.
  r = RunAida("edit --method demonstration --demo-epochs 5 --grid 8 --model " + d + "/aida.json --data " + d + "/ds.aidads --out " + d +
              "/demonstrated/aida-demonstrated.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("4 learned states + near-crash states 4-6 + close-gap state 7"));
  const nlohmann::json demonstrated = ReadJsonFile(dir / "demonstrated/aida-demonstrated_edit/edit.json");
  EXPECT_EQ(demonstrated["method"], "demonstration");
  EXPECT_EQ(demonstrated["learned"]["learned_parameters_changed"], 0);
  EXPECT_GT(demonstrated["demonstration"]["demonstrations"].get<int>(), 0);
  EXPECT_GT(demonstrated["demonstration"]["tuned_parameters"].get<int>(), 0);
  // The required-deceleration trigger, resolved to the learned strongest brake, is what the report states.
  r = RunAida("edit --grid 8 --trigger drac --model " + d + "/aida.json --out " + d + "/edited-drac/aida-drac.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("DRAC >= "));
  const nlohmann::json drac = ReadJsonFile(dir / "edited-drac/aida-drac_edit/edit.json");
  EXPECT_EQ(drac["options"]["trigger"], "drac");
  EXPECT_DOUBLE_EQ(drac["options"]["min_drac_mps2"].get<double>(), -model_io::ReadModelFile(dir / "aida.json").discretisation.mixture.means.minCoeff());
}

// Hostile inputs of issue 18, each refused with its cause before any work and without leaving output.
TEST(AidaCli, HostileInputsAreRefusedBeforeAnyWork) {
  testing::TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_NO_FATAL_FAILURE(PrepareFollowingDataset(dir));
  RunResult r;
  const std::string train = "train -q --data " + d + "/ds.aidads --discretisation " + d + "/disc.json ";

  // Option values that parse but make no sense, and options of another model (which would be ignored):
  // usage errors (exit 2) that name the option.
  for (const std::string bad : {"--batch 0", "--epochs 0", "--epochs -3", "--lr nan", "--lr inf", "--seed -1", "--validation-fraction 1.0",
                                 "--states 0", "--lambda 0.2", "--fit trajectory", "--flow-hidden 30"}) {
    r = RunAida(train + "--model bc-mlp " + bad + " --out " + d + "/bad.json");
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(bad.substr(0, bad.find(' ')))) << bad;
  }
  r = RunAida("preprocess -q --max-lead-gap -1 --map " + d + "/road.osm --tracks " + d + "/vehicle_tracks_000.csv --out " + d + "/bad.aidads");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.aidads"));

  // An output that cannot be written is refused before training (a file where a folder is needed).
  r = RunAida(train + "--model bc-mlp --epochs 2 --out " + d + "/ds.aidads/model.json");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("is a file, not a directory"));
  r = RunAida("evaluate offline --data " + d + "/ds.aidads --model " + d + "/none.json --out " + d + "/disc.json");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--out"));

  // Training that diverges exits non-zero and writes no model.
  r = RunAida(train + "--model aida --states 4 --horizon 5 --epochs 3 --lr 1e6 --out " + d + "/diverged.json");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("diverged"));
  EXPECT_FALSE(std::filesystem::exists(dir / "diverged.json"));

  // Model files whose parameters parse but are meaningless are refused on load.
  r = RunAida(train + "--model idm --out " + d + "/idm.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json idm = ReadJsonFile(dir / "idm.json");
  idm["parameters"][1] = -1.0;  // tau
  WriteJsonFile(dir / "idm-bad.json", idm, 1);
  r = RunAida("evaluate offline --data " + d + "/ds.aidads --model " + d + "/idm-bad.json --out " + d + "/eval-bad");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("tau_s"));
  r = RunAida(train + "--model aida --states 4 --horizon 5 --epochs 2 --out " + d + "/aida.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json aida = ReadJsonFile(dir / "aida.json");
  for (auto& v : aida["parameters"]) v = 1e30;
  WriteJsonFile(dir / "aida-bad.json", aida, 1);
  r = RunAida("inspect --model " + d + "/aida-bad.json --data " + d + "/ds.aidads --out " + d + "/inspect-bad");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("non-finite"));
  EXPECT_FALSE(std::filesystem::exists(dir / "eval-bad"));
  EXPECT_FALSE(std::filesystem::exists(dir / "inspect-bad"));

  // A model type that does not exist is refused before the discretisation is fitted.
  r = RunAida("train -q --model lstm --data " + d + "/ds.aidads --out " + d + "/lstm.json");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("lstm"));
  // Two models of the same file name would overwrite each other's results.
  std::filesystem::create_directories(dir / "other");
  std::filesystem::copy_file(dir / "idm.json", dir / "other/idm.json");
  r = RunAida("evaluate offline --data " + d + "/ds.aidads --model " + d + "/idm.json --model " + d + "/other/idm.json --out " + d + "/eval-twice");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("same name"));
  // The same tracks twice, a header-only track file, a config key given twice, a config of another scenario.
  const std::string tracks = d + "/vehicle_tracks_000.csv";
  std::filesystem::create_directories(dir / "copy");
  std::filesystem::copy_file(tracks, dir / "copy/vehicle_tracks_000.csv");
  r = RunAida("preprocess -q --map " + d + "/road.osm --tracks " + tracks + " --tracks " + d + "/copy/vehicle_tracks_000.csv --out " + d + "/twice.aidads");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("given twice"));
  const std::string track_text = ReadWholeFile(tracks);
  WriteFileAtomically(dir / "empty/vehicle_tracks_000.csv", [&](std::ostream& os) { os << track_text.substr(0, track_text.find('\n') + 1); });
  r = RunAida("preprocess -q --map " + d + "/road.osm --tracks " + d + "/empty/vehicle_tracks_000.csv --out " + d + "/empty.aidads");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("no track rows"));
  WriteFileAtomically(dir / "twice.json", [](std::ostream& os) { os << R"({"groups": {"dense": [1000]}, "groups": {"dense": [2000]}})"; });
  r = RunAida("preprocess -q --config " + d + "/twice.json --map " + d + "/road.osm --tracks " + tracks + " --out " + d + "/k.aidads");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("field 'groups': key given twice"));
  WriteFileAtomically(dir / "other.json", [](std::ostream& os) { os << R"({"scenario": "Other", "groups": {"dense": [1000]}})"; });
  r = RunAida("preprocess -q --config " + d + "/other.json --scenario Mine --map " + d + "/road.osm --tracks " + tracks + " --out " + d + "/k.aidads");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--scenario is 'Mine'"));
  EXPECT_FALSE(std::filesystem::exists(dir / "twice.aidads"));
  EXPECT_FALSE(std::filesystem::exists(dir / "k.aidads"));

  // Map nodes outside UTM's latitudes or the longitudes are refused with the node's line.
  for (const std::string coordinate : {"lat=\"89.9\"", "lat=\"91\"", "lon=\"1000\""}) {
    std::filesystem::copy_file(dir / "road.osm", dir / "hostile.osm", std::filesystem::copy_options::overwrite_existing);
    const std::string key = coordinate.substr(0, 4);
    std::string text = ReadWholeFile(dir / "hostile.osm");
    const std::size_t at = text.find(key + "\"");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, text.find('"', at + 5) + 1 - at, coordinate);
    WriteFileAtomically(dir / "hostile.osm", [&](std::ostream& os) { os << text; });
    r = RunAida("preprocess -q --map " + d + "/hostile.osm --tracks " + d + "/vehicle_tracks_000.csv --out " + d + "/hostile.aidads");
    EXPECT_EQ(r.exit_code, 3) << coordinate << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("hostile.osm:")) << coordinate;
    EXPECT_THAT(r.output, HasSubstr(key == "lat=" ? "latitude" : "longitude")) << coordinate;
    EXPECT_FALSE(std::filesystem::exists(dir / "hostile.aidads"));
  }
}

// Welch's t from two samples, written out here independently of evaluation/statistics.
double WelchT(const std::vector<double>& a, const std::vector<double>& b) {
  const auto moments = [](const std::vector<double>& x) {
    double m = 0, v = 0;
    for (double e : x) m += e / x.size();
    for (double e : x) v += (e - m) * (e - m) / (x.size() - 1);
    return std::pair<double, double>(m, v / x.size());
  };
  const auto [ma, va] = moments(a);
  const auto [mb, vb] = moments(b);
  return (ma - mb) / std::sqrt(va + vb);
}

TEST(AidaCli, PaperRunsEveryStageResumesAndReports) {
  testing::TempDir dir;
  testing::WriteFollowingScene(dir.path());
  const std::string d = dir.path().string();
  RunResult r = RunAida("preprocess -q --map " + d + "/road.osm --tracks " + d + "/vehicle_tracks_000.csv --out " + d + "/ds.aidads");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string paper = "paper -q --quick --ablation --lambda-sweep --seeds 3 --epochs 3 --episodes 4 --samples 5 --jobs 2 --data " + d +
                            "/ds.aidads --out " + d + "/paper";
  r = RunAida(paper);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("MAE IQM"));
  EXPECT_THAT(r.output, HasSubstr("(0 reused)"));
  const std::filesystem::path out = dir / "paper";
  const std::string report = ReadWholeFile(out / "report.md");
  EXPECT_THAT(report, HasSubstr("Welch's t-tests"));
  EXPECT_THAT(report, HasSubstr("Fitted IDM parameters"));
  EXPECT_THAT(report, HasSubstr("## Protocol vs the paper"));
  EXPECT_THAT(report, HasSubstr("by vehicle (recording, track id)"));
  EXPECT_THAT(report, HasSubstr("shared MADE flow 2 x 30"));
  EXPECT_THAT(report, HasSubstr("## Ablations of the paper's fixed choices"));
  EXPECT_THAT(report, HasSubstr("| AIDA S=10 | dense | 2 |"));
  EXPECT_THAT(report, HasSubstr("## The observation weight λ"));
  // The sweep's default value is the protocol's AIDA, not a second training of it.
  EXPECT_FALSE(std::filesystem::exists(out / "runs" / "aida-lambda0.2"));
  for (const char* variant : {"aida-gauss", "aida-s10", "aida-s30", "aida-h10", "aida-k15", "aida-diag", "aida-pred5", "aida-lambda0.05", "aida-lambda1"}) {
    EXPECT_TRUE(std::filesystem::exists(out / "runs" / variant / "seed1" / "done.json")) << variant;
    EXPECT_FALSE(std::filesystem::exists(out / "runs" / variant / "seed2")) << variant << ": only --extra-seeds (quick: 2) seeds";
  }
  EXPECT_EQ(model_io::ReadModelFile(out / "runs/aida-k15/seed0/aida-k15-seed0.json").discretisation.mixture.num_components(), 15);
  EXPECT_EQ(model_io::ReadModelFile(out / "runs/aida-gauss/seed0/aida-gauss-seed0.json").hyperparameters["flow_hidden"].get<int>(), 0);
  EXPECT_EQ(model_io::ReadModelFile(out / "runs/aida/seed0/aida-seed0.json").hyperparameters["flow_hidden"].get<int>(), 30);
  for (const char* png : {"lambda_trade_off", "mae_iqm_per_seed", "ade_iqm_per_seed", "collision_rate_per_seed", "offline_predictions", "ade_over_time",
                          "aida_observations_by_action", "aida_observations_by_state", "aida_observations_by_preference",
                          "aida_beliefs_worst_offline", "aida_beliefs_online"}) {
    const std::filesystem::path file = out / "figures" / (std::string(png) + ".png");
    ASSERT_TRUE(std::filesystem::exists(file)) << file;
    EXPECT_EQ(ReadWholeFile(file).substr(1, 3), "PNG") << file;
    EXPECT_THAT(report, HasSubstr("figures/" + std::string(png) + ".png"));
  }

  // seeds.csv carries each run's own evaluation results, and welch.csv the t of those values.
  const CsvTable seeds = CsvTable::Read(out / "seeds.csv");
  std::map<std::string, std::vector<double>> mae_by_model;
  for (std::size_t i = 0; i < seeds.num_rows(); ++i) {
    const std::string model = seeds.Text(i, seeds.Column("model")), seed = seeds.Text(i, seeds.Column("seed"));
    const nlohmann::json offline = ReadJsonFile(out / "runs" / model / ("seed" + seed) / "offline.json");
    const double mae = seeds.Number(i, seeds.Column("mae_iqm_mps2"));
    EXPECT_NEAR(mae, offline["results"][model + "-seed" + seed][seeds.Text(i, seeds.Column("group"))]["mae_iqm_mps2"].get<double>(), 1e-5 * mae);
    if (seeds.Text(i, seeds.Column("group")) == "dense") mae_by_model[model].push_back(mae);
  }
  ASSERT_EQ(mae_by_model["aida"].size(), 3u);
  ASSERT_EQ(mae_by_model["aida-s10"].size(), 2u);
  const CsvTable welch = CsvTable::Read(out / "welch.csv");
  bool checked = false;
  for (std::size_t i = 0; i < welch.num_rows(); ++i) {
    if (welch.Text(i, 0) != "mae_iqm_mps2" || welch.Text(i, 1) != "dense" || welch.Text(i, 2) != "bc-mlp") continue;
    EXPECT_NEAR(welch.Number(i, welch.Column("t")), WelchT(mae_by_model["bc-mlp"], mae_by_model["aida"]), 1e-3);
    checked = true;
  }
  EXPECT_TRUE(checked);

  // A rerun reuses every finished job and leaves their files alone.
  const auto model_file = out / "runs/aida/seed1/aida-seed1.json";
  const auto before = std::filesystem::last_write_time(model_file);
  r = RunAida(paper);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::smatch jobs;
  ASSERT_TRUE(std::regex_search(r.output, jobs, std::regex("([0-9]+) jobs \\(([0-9]+) reused\\)"))) << r.output;
  EXPECT_EQ(jobs[1].str(), jobs[2].str()) << r.output;
  EXPECT_EQ(std::filesystem::last_write_time(model_file), before);

  r = RunAida("paper --models idm,gpt --data " + d + "/ds.aidads --out " + d + "/paper-bad");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("gpt"));
  EXPECT_FALSE(std::filesystem::exists(dir / "paper-bad"));
}

// Every file under `dir` that a reader would take as a result: not a temporary file of a killed writer.
std::vector<std::filesystem::path> TemporaryFilesUnder(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> found;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(entry.path());
  }
  return found;
}

// Every JSON file under `dir` parses: a SIGKILL never leaves a truncated result (writes are atomic).
void ExpectEveryJsonWhole(const std::filesystem::path& dir) {
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    EXPECT_NO_THROW(ReadJsonFile(entry.path())) << entry.path();
  }
}

// seeds.csv without its last column, wall_s (the one that differs between runs of the same jobs).
std::string ResultsOf(const std::string& seeds_csv) {
  std::string out;
  std::istringstream in(seeds_csv);
  for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
  EXPECT_EQ(seeds_csv.substr(seeds_csv.find('\n') - 7, 7), ",wall_s");
  return out;
}

long CountDoneRuns(const std::filesystem::path& runs) {
  long n = 0;
  if (!std::filesystem::exists(runs)) return 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(runs)) n += entry.path().filename() == "done.json";
  return n;
}

// Issue 18: `aida paper` killed by SIGKILL (no handler runs) in the middle of training and in the middle of
// writing its report; a rerun removes what the killed run left, reuses exactly the finished jobs, and gives
// the uninterrupted run's results.
TEST(AidaCli, PaperKilledMidwayResumesWithTheSameResults) {
  testing::TempDir dir;
  testing::WriteFollowingScene(dir.path());
  const std::string d = dir.path().string();
  ASSERT_EQ(RunAida("preprocess -q --map " + d + "/road.osm --tracks " + d + "/vehicle_tracks_000.csv --out " + d + "/ds.aidads").exit_code, 0);
  const auto paper = [&](const std::string& out) {
    return "paper -q --quick --seeds 2 --epochs 3 --episodes 4 --samples 5 --jobs 2 --data " + d + "/ds.aidads --out " + d + "/" + out;
  };
  RunResult r = RunAida(paper("reference"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::smatch jobs;
  ASSERT_TRUE(std::regex_search(r.output, jobs, std::regex("([0-9]+) jobs \\(0 reused\\)"))) << r.output;
  const long total_jobs = std::stol(jobs[1].str());
  const std::string reference_seeds = ResultsOf(ReadWholeFile(dir / "reference/seeds.csv"));

  // Killed while the models train: after the first run finished, before the last.
  const pid_t killed = testing::StartProgram(AIDA_BINARY, paper("killed"), d + "/killed.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (CountDoneRuns(dir / "killed/runs") < 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(killed, SIGKILL);
  EXPECT_EQ(testing::WaitProgram(killed), -SIGKILL);
  const long done_when_killed = CountDoneRuns(dir / "killed/runs");
  ASSERT_GE(done_when_killed, 1);
  ASSERT_FALSE(std::filesystem::exists(dir / "killed/report.md")) << "the kill came too late to test a resume";
  ExpectEveryJsonWhole(dir / "killed");
  std::printf("killed in training with %ld of %ld jobs done, %zu temporary file(s) left\n", done_when_killed, total_jobs,
              TemporaryFilesUnder(dir / "killed").size());
  r = RunAida(paper("killed"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(std::regex_search(r.output, jobs, std::regex("([0-9]+) jobs \\(([0-9]+) reused\\)"))) << r.output;
  EXPECT_EQ(std::stol(jobs[1].str()), total_jobs);
  // Reused: the finished runs (and the discretisation); the others, killed mid-job, ran again.
  EXPECT_GE(std::stol(jobs[2].str()), done_when_killed);
  EXPECT_LT(std::stol(jobs[2].str()), total_jobs);
  EXPECT_EQ(ResultsOf(ReadWholeFile(dir / "killed/seeds.csv")), reference_seeds);
  EXPECT_EQ(TemporaryFilesUnder(dir / "killed"), std::vector<std::filesystem::path>{});

  // Killed while it writes the figures and the report: every job is reused, so the run is only the
  // aggregation. One run is watched for when its first figure appears (F) and when it ends (T); the others
  // are killed at F + 10 %, 50 % and 90 % of T - F.
  const auto aggregate = [&] {
    std::filesystem::remove(dir / "reference/report.md");
    std::filesystem::remove_all(dir / "reference/figures");
    std::filesystem::remove(dir / "reference/seeds.csv");
  };
  const auto seconds_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  aggregate();
  auto start = std::chrono::steady_clock::now();
  const pid_t watched = testing::StartProgram(AIDA_BINARY, paper("reference"), d + "/aggregate.log");
  while (!std::filesystem::exists(dir / "reference/figures") && seconds_since(start) < 300) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const double figures_s = seconds_since(start);
  ASSERT_EQ(testing::WaitProgram(watched), 0) << ReadWholeFile(dir / "aggregate.log");
  const double aggregation_s = seconds_since(start);
  for (const double fraction : {0.1, 0.5, 0.9}) {
    aggregate();
    start = std::chrono::steady_clock::now();
    const pid_t writer = testing::StartProgram(AIDA_BINARY, paper("reference"), d + "/aggregate.log");
    std::this_thread::sleep_for(std::chrono::duration<double>(figures_s + fraction * (aggregation_s - figures_s)));
    ::kill(writer, SIGKILL);
    testing::WaitProgram(writer);
    ExpectEveryJsonWhole(dir / "reference");
    std::printf("killed %.2f s into the %.2f s aggregation (figures from %.2f s): %zu figure(s), report %s, %zu temporary file(s) left\n",
                seconds_since(start), aggregation_s, figures_s,
                std::filesystem::exists(dir / "reference/figures")
                    ? static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(dir / "reference/figures"), {}))
                    : 0u,
                std::filesystem::exists(dir / "reference/report.md") ? "written" : "not yet written", TemporaryFilesUnder(dir / "reference").size());
    if (std::filesystem::exists(dir / "reference/report.md")) {
      EXPECT_THAT(ReadWholeFile(dir / "reference/report.md"), HasSubstr("## Protocol vs the paper")) << "killed at " << fraction;
    }
    r = RunAida(paper("reference"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr(fmt::format("{} jobs ({} reused)", total_jobs, total_jobs)));
    EXPECT_EQ(ResultsOf(ReadWholeFile(dir / "reference/seeds.csv")), reference_seeds) << "killed at " << fraction;
    EXPECT_THAT(ReadWholeFile(dir / "reference/report.md"), HasSubstr("## Protocol vs the paper"));
    EXPECT_EQ(TemporaryFilesUnder(dir / "reference"), std::vector<std::filesystem::path>{}) << "killed at " << fraction;
  }
}

}  // namespace
}  // namespace aida
