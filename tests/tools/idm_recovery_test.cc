// The IDM recovery target (scenarios/stop_and_go/scenario_one_idm.json): SUMO drivers that are all one known
// IDM, recorded with video-like tracking noise, smoothed as the main job smooths real data; the fitted IDM
// must give back the drivers' parameters. The truth comes from the recording's own sidecar (drivers_000.json)
// and from the net's lane speed (v0 = lane speed x speedFactor), not from constants in this file.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <regex>
#include <string>

#include "core/atomic_file.h"
#include "core/json_file.h"
#include "model_io/model_file.h"
#include "test_util/run_program.h"
#include "test_util/synthetic_road.h"

namespace aida {
namespace {

constexpr const char* kScenario = "scenarios/stop_and_go/scenario_one_idm.json";
constexpr const char* kName = "AIDA_Stop_And_Go_One_IDM";

testing::RunResult RunAida(const std::string& args) { return testing::RunProgram(AIDA_BINARY, args); }

// v0, tau, d0, a_max, b of the recorded drivers (every track has the same; checked).
std::array<double, 5> TrueParameters(const std::filesystem::path& root) {
  const nlohmann::json drivers = ReadJsonFile(root / "recorded_trackfiles" / kName / "drivers_000.json");
  const nlohmann::json& first = drivers["tracks"].at(0)["parameters"];
  for (const nlohmann::json& track : drivers["tracks"]) {
    EXPECT_EQ(track["car_follow_model"], "IDM");
    EXPECT_EQ(track["parameters"]["tau"], first["tau"]);
    EXPECT_EQ(track["parameters"]["accel"], first["accel"]);
  }
  // The recorded lane's speed limit: edge "up" of the scenario's net.
  const std::string net = ReadWholeFile("scenarios/stop_and_go/" + ReadJsonFile(kScenario)["net"].get<std::string>());
  std::smatch m;
  EXPECT_TRUE(std::regex_search(net, m, std::regex(R"re(<lane id="up_0"[^>]*speed="([0-9.]+)")re")));
  const double v0 = std::stod(m[1]) * first["speedFactor"].get<double>();
  return {v0, first["tau"], first["minGap"], first["accel"], first["decel"]};
}

std::string Describe(const std::array<double, 5>& truth, const Eigen::VectorXd& fit) {
  static const char* names[] = {"v0", "tau", "d0", "a_max", "b"};
  std::string s;
  for (int k = 0; k < 5; ++k) s += std::string(names[k]) + " " + std::to_string(fit[k]) + " (truth " + std::to_string(truth[k]) + ") ";
  return s;
}

// Generates the one-IDM recording under `root` (tracking noise `noise_m`; the scenario's when negative),
// smooths with sema:0.5 (the main job's setting for tracked data) and fits the IDM with `fit`.
model_io::ModelFile GenerateAndFit(const std::filesystem::path& root, double noise_m, const std::string& fit) {
  const std::string r = root.string();
  std::string generate = std::string("generate -q --scenario ") + kScenario + " --out " + r + " --seed 1";
  if (noise_m >= 0) generate += " --position-noise " + std::to_string(noise_m);
  testing::RunResult run = RunAida(generate);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  run = RunAida("preprocess -q --interaction-root " + r + " --scenario " + kName + " --config " + r + "/maps/" + kName +
                ".preprocess.json --smooth sema:0.5 --out " + r + "/ds.aidads");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  run = RunAida("train -q --model idm --fit " + fit + " --data " + r + "/ds.aidads --out " + r + "/idm.json");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  return model_io::ReadModelFile(root / "idm.json");
}

// The field's calibration on noisy, smoothed stop-and-go data: every parameter within 10 %, none on a bound.
// (Measured, seeds 1-3: |error| <= 8.3 %, largest on tau and b.)
TEST(IdmRecovery, TrajectoryFitRecoversTheIdmFromNoisyStopAndGoData) {
  testing::TempDir dir;
  const model_io::ModelFile model = GenerateAndFit(dir.path(), -1, "trajectory");
  const std::array<double, 5> truth = TrueParameters(dir.path());
  const Eigen::VectorXd& fit = model.parameters;
  ASSERT_GE(fit.size(), 5);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(fit[k] / truth[k], 1.0, 0.10) << Describe(truth, fit);
  EXPECT_TRUE(model.training["on_bounds"].empty()) << model.training.dump();
}

// The paper's one-step fit on the same drivers without tracking noise: within 5 %, which holds only because a
// car at rest is scored by its realised acceleration (models::RealisedAcceleration; without it d0 came out 16 %
// low and tau 9 % high). With tracking noise the one-step fit is biased by the noise in its regressors (d0
// about 30 % low): that is measured in the closing note, not asserted here.
TEST(IdmRecovery, OneStepFitRecoversTheIdmFromExactPositions) {
  testing::TempDir dir;
  const model_io::ModelFile model = GenerateAndFit(dir.path(), 0.0, "one-step");
  const std::array<double, 5> truth = TrueParameters(dir.path());
  const Eigen::VectorXd& fit = model.parameters;
  ASSERT_GE(fit.size(), 5);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(fit[k] / truth[k], 1.0, 0.05) << Describe(truth, fit);
  EXPECT_TRUE(model.training["on_bounds"].empty()) << model.training.dump();
}

}  // namespace
}  // namespace aida
