// End-to-end checks of `aida-sumo`: a mixed-traffic run on the default highway, determinism, bad input,
// and replayed leads from a preprocessed dataset.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "core/atomic_file.h"
#include "core/csv_table.h"
#include "core/json_file.h"
#include "test_util/model_files.h"
#include "test_util/run_program.h"
#include "test_util/synthetic_road.h"
#include "test_util/virtual_display.h"

namespace aida {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

testing::RunResult RunAidaSumo(const std::string& args) { return testing::RunProgram(AIDA_SUMO_BINARY, args); }

const std::string kTraffic = std::string(AIDA_SOURCE_DIR) + "/scenarios/merging_zs/traffic.sumocfg";

TEST(AidaSumoCli, MixedTrafficRunIsReportedAndDeterministic) {
  testing::TempDir dir;
  testing::WriteRandomMlpModel(dir / "mlp.json", 3);
  const std::string common = "run -q -c " + kTraffic + " --share 0.5 --share-model " + (dir / "mlp.json").string() +
                             " --speed-mode safe --end 90 --seed 4 --fcd --out ";
  testing::RunResult r = RunAidaSumo(common + (dir / "a").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("mlp.json"));
  const nlohmann::json summary = ReadJsonFile(dir / "a/summary.json");
  EXPECT_GT(summary["vehicles_by_model"][(dir / "mlp.json").string()].get<int>(), 5);
  EXPECT_GT(summary["agent_steps"].get<long>(), 1000);
  EXPECT_EQ(summary["collisions_involving_controlled"].get<long>(), 0);  // SUMO's safety envelope kept
  EXPECT_GT(summary["clipped_share"].get<double>(), 0.0);               // ... and it did intervene
  EXPECT_THAT(ReadWholeFile(dir / "a/controlled_fcd.csv"), HasSubstr("commanded_accel_mps2,realised_accel_mps2"));
  // The envelope's condition is audited on both kinds of drivers (also without --safety envelope).
  for (const char* drivers : {"controlled", "sumo"}) {
    const nlohmann::json& tally = summary["envelope"]["audit"][drivers];
    EXPECT_GT(tally["vehicle_steps"].get<long>(), 50) << drivers;
    EXPECT_LE(tally["above_safe_speed"].get<long>(), tally["vehicle_steps"].get<long>()) << drivers;
  }
  EXPECT_THAT(r.output, HasSubstr("envelope's condition"));
  // The headway distributions are of car following (a moving car with a leader within 60 m), recomputed
  // here from every 1 Hz sample the CSV keeps.
  const CsvTable headways = CsvTable::Read(dir / "a/headways.csv");
  std::array<std::vector<double>, 2> following;  // SUMO's drivers, model-driven
  long beyond_range = 0;
  for (std::size_t i = 0; i < headways.num_rows(); ++i) {
    if (headways.Number(i, headways.Column("speed_mps")) <= 1.0) continue;
    if (headways.Number(i, headways.Column("gap_m")) > 60.0) {
      ++beyond_range;
      continue;
    }
    following[headways.Number(i, headways.Column("controlled")) == 1].push_back(headways.Number(i, headways.Column("time_headway_s")));
  }
  EXPECT_GT(beyond_range, 0);  // the CSV keeps leaders up to 100 m ahead
  const nlohmann::json& reported = summary["time_headway_s"];
  for (const auto& [key, samples] : {std::pair{"sumo", following[0]}, std::pair{"controlled", following[1]}}) {
    ASSERT_EQ(reported[key]["samples"].get<std::size_t>(), samples.size()) << key;
    std::vector<double> sorted = samples;
    std::sort(sorted.begin(), sorted.end());
    const double median_s = sorted.size() % 2 ? sorted[sorted.size() / 2] : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
    EXPECT_NEAR(reported[key]["p50"].get<double>(), median_s, 1e-3) << key;  // the CSV rounds to 1 ms
  }
  r = RunAidaSumo(common + (dir / "b").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadWholeFile(dir / "a/controlled_fcd.csv"), ReadWholeFile(dir / "b/controlled_fcd.csv"));
}

// The safety table: a baseline and model x {none, envelope} runs, aggregated; a rerun reuses every run; a
// missing model file is refused before anything runs.
TEST(AidaSumoCli, StudyTabulatesEveryModelWithAndWithoutTheEnvelope) {
  testing::TempDir dir;
  testing::WriteRandomMlpModel(dir / "mlp.json", 3);
  testing::WriteIdmModel(dir / "idm.json", {16.0, 1.2, 2.0, 1.0, 1.5});
  const std::string args = "study -q -c " + kTraffic + " --share 0.5 --end 150 --jobs 2 --model MLP=" + (dir / "mlp.json").string() +
                           " --model IDM=" + (dir / "idm.json").string() + " --out " + (dir / "study").string();
  testing::RunResult r = RunAidaSumo(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("5 runs (5 to do, 0 reused)"));
  const CsvTable table = CsvTable::Read(dir / "study/study.csv");
  ASSERT_EQ(table.num_rows(), 5u);
  const std::size_t model = table.Column("model"), safety = table.Column("safety"), rate = table.Column("intervention_rate");
  for (std::size_t i = 0; i < table.num_rows(); ++i) {
    const nlohmann::json summary =
        ReadJsonFile(dir / "study/runs" / (table.Text(i, model) + "_" + table.Text(i, safety) + "_seed1") / "summary.json");
    EXPECT_EQ(table.Number(i, table.Column("contacts")), summary["collisions"].get<double>());
    if (table.Text(i, safety) == "none") {
      EXPECT_EQ(table.Number(i, rate), 0.0);
      continue;
    }
    // The rate per vType: each model's tallies by vType add up to its own, and the CSV lists them pooled.
    std::map<std::string, std::pair<long, long>> by_type;
    for (const auto& [file, m] : summary["envelope"]["by_model"].items()) {
      long steps = 0, interventions = 0;
      for (const auto& [type_id, t] : m["by_vtype"].items()) {
        steps += t["agent_steps"].get<long>();
        interventions += t["interventions"].get<long>();
        by_type[type_id].first += t["agent_steps"].get<long>();
        by_type[type_id].second += t["interventions"].get<long>();
      }
      EXPECT_EQ(steps, m["agent_steps"].get<long>()) << file;
      EXPECT_EQ(interventions, m["interventions"].get<long>()) << file;
    }
    EXPECT_FALSE(by_type.empty()) << table.Text(i, model);
    std::istringstream listed(table.Text(i, table.Column("intervention_rate_by_vtype")));
    std::map<std::string, double> rates;
    for (std::string pair; listed >> pair;) rates[pair.substr(0, pair.find('='))] = std::stod(pair.substr(pair.find('=') + 1));
    ASSERT_EQ(rates.size(), by_type.size()) << listed.str();
    for (const auto& [type_id, t] : by_type) {
      EXPECT_NEAR(rates[type_id], static_cast<double>(t.second) / static_cast<double>(t.first), 1e-5) << type_id;  // 6 digits
    }
  }
  EXPECT_EQ(table.Text(0, model), "none");
  EXPECT_DOUBLE_EQ(table.Number(0, table.Column("throughput_vs_baseline")), 1.0);
  EXPECT_THAT(ReadWholeFile(dir / "study/study.md"), HasSubstr("| MLP | envelope |"));
  r = RunAidaSumo(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("5 runs (0 to do, 5 reused)"));
  r = RunAidaSumo("study -q -c " + kTraffic + " --model X=" + (dir / "missing.json").string() + " --out " + (dir / "study2").string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("missing.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "study2"));
}

// envelope-emergency: the envelope assuming the car's emergencyDecel, beside the default assumption.
TEST(AidaSumoCli, StudyRunsTheEnvelopeUnderBothBrakingAssumptions) {
  testing::TempDir dir;
  testing::WriteRandomMlpModel(dir / "mlp.json", 3);
  testing::RunResult r = RunAidaSumo("study -q -c " + kTraffic + " --share 0.5 --end 60 --safety envelope --safety envelope-emergency --model MLP=" +
                                     (dir / "mlp.json").string() + " --out " + (dir / "study").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadJsonFile(dir / "study/runs/MLP_envelope_seed1/summary.json")["envelope"]["assumed_braking"], "decel");
  EXPECT_EQ(ReadJsonFile(dir / "study/runs/MLP_envelope-emergency_seed1/summary.json")["envelope"]["assumed_braking"], "emergency");
  EXPECT_THAT(ReadWholeFile(dir / "study/study.md"), HasSubstr("| MLP | envelope-emergency |"));
  r = RunAidaSumo("study -q -c " + kTraffic + " --safety envelope-decel --model MLP=" + (dir / "mlp.json").string() + " --out " + (dir / "bad").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--safety"));
}

// The training support: each run reports the model cars' car-following steps outside it (summary.json and the
// study's column); with --outside-support law those steps, and only those, are driven by the law; the setting
// is part of what a study reuses; a model file without a support is refused with the law, naming the field.
TEST(AidaSumoCli, StudyCountsAndOptionallyLawDrivesTheStepsOutsideTheTrainingSupport) {
  testing::TempDir dir;
  testing::WriteRandomMlpModel(dir / "mlp.json", 3);
  testing::WriteSupportedModel(dir / "mlp.json", dir / "supported.json", 12.0, 30.0);  // slower cars are outside
  const std::string args = "study -q -c " + kTraffic + " --share 0.5 --end 90 --safety none --model MLP=" + (dir / "supported.json").string();
  for (const char* driver : {"model", "law"}) {
    SCOPED_TRACE(driver);
    const fs::path out = dir / (std::string("study-") + driver);
    testing::RunResult r = RunAidaSumo(args + " --outside-support " + driver + " --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json support = ReadJsonFile(out / "runs/MLP_none_seed1/summary.json")["training_support"];
    EXPECT_EQ(support["driver"], driver);
    const nlohmann::json& t = support["by_model"][(dir / "supported.json").string()];
    ASSERT_TRUE(t["recorded"].get<bool>());
    const long outside = t["outside_steps"].get<long>(), steps = t["car_following_steps"].get<long>();
    EXPECT_GT(outside, 0);
    EXPECT_LT(outside, steps);
    EXPECT_EQ(t["law_steps"].get<long>(), std::string(driver) == "law" ? outside : 0);
    EXPECT_GT(t["features"]["speed_mps"]["below_share"].get<double>(), 0.0);
    EXPECT_EQ(t["features"]["gap_m"]["below_share"].get<double>(), 0.0);
    const CsvTable table = CsvTable::Read(out / "study.csv");
    ASSERT_EQ(table.num_rows(), 2u);
    EXPECT_NEAR(table.Number(1, table.Column("outside_support")), static_cast<double>(outside) / static_cast<double>(steps), 1e-6);  // 6 digits
    EXPECT_THAT(ReadWholeFile(out / "study.md"), HasSubstr("outside the demonstrations"));
  }
  // The same folder with the same driver reuses its runs; with the other one it runs them again.
  testing::RunResult r = RunAidaSumo(args + " --outside-support law --out " + (dir / "study-law").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 runs (0 to do, 2 reused)"));
  r = RunAidaSumo(args + " --outside-support model --out " + (dir / "study-law").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 runs (2 to do, 0 reused)"));
  r = RunAidaSumo("run -q -c " + kTraffic + " --share 0.5 --end 10 --outside-support law --share-model " + (dir / "mlp.json").string() +
                  " --out " + (dir / "refused").string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("discretisation.support"));
  EXPECT_FALSE(fs::exists(dir / "refused/summary.json"));
}

// Issue 19: `aida sweep`'s SUMO grid (models x shares x an aida-sumo run option) runs aida-sumo run per cell;
// its table holds every run's own summary, and a rerun reuses them all.
TEST(AidaSumoCli, SweepRunsTheSumoGridAndTabulatesEachRun) {
  testing::TempDir dir;
  testing::WriteIdmModel(dir / "idm.json", {16.0, 1.2, 2.0, 1.0, 1.5});
  {
    std::ofstream spec(dir / "sweep.json");
    spec << R"({"sumo": {"scenarios": [")" << kTraffic << R"("], "models": {"idm": ")" << (dir / "idm.json").string()
         << R"("}, "shares": [0.2, 0.5], "seeds": [1], "end": 60, "options": {"--safety": ["none", "envelope"]}}})";
  }
  const std::string args = "sweep -q --jobs 2 --spec " + (dir / "sweep.json").string() + " --out " + (dir / "sweep").string();
  testing::RunResult r = testing::RunProgram(AIDA_BINARY, args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("4 job(s): 0 discretisation(s), 0 training run(s), 4 SUMO run(s)"));
  const CsvTable table = CsvTable::Read(dir / "sweep/results.csv");
  ASSERT_EQ(table.num_rows(), 4u * 5u);  // 4 runs x 5 metrics
  for (std::size_t i = 0; i < table.num_rows(); ++i) {
    if (table.Text(i, table.Column("metric")) != "contacts") continue;
    const std::string parameters = table.Text(i, table.Column("parameters"));  // share=S;safety=X
    const std::string share = parameters.substr(6, parameters.find(';') - 6), safety = parameters.substr(parameters.find("safety="));
    const nlohmann::json summary = ReadJsonFile(dir / "sweep/sumo/traffic/idm" / ("share" + share) / safety / "seed1/summary.json");
    EXPECT_EQ(table.Number(i, table.Column("value")), summary["collisions"].get<double>()) << parameters;
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "sweep/figures/sumo_share_contacts.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "sweep/figures/sumo_safety_throughput_veh_per_h.png"));
  EXPECT_THAT(ReadWholeFile(dir / "sweep/results.md"), HasSubstr("| traffic | idm | 0.5 | safety=envelope |"));
  r = testing::RunProgram(AIDA_BINARY, args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("4 jobs (4 reused)"));
}

TEST(AidaSumoCli, BadModelFailsAtStartAndWritesNothing) {
  testing::TempDir dir;
  testing::RunResult r = RunAidaSumo("run -q -c " + kTraffic + " --share 0.2 --share-model " + (dir / "nope.json").string() + " --out " +
                                     (dir / "out").string());
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("nope.json"));
  EXPECT_FALSE(fs::exists(dir / "out/summary.json"));
  r = RunAidaSumo("run -q -c " + kTraffic + " --model car_idm --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("VTYPE=MODEL_FILE"));
  // A vType the scenario does not define would drive nothing.
  r = RunAidaSumo("run -q -c " + kTraffic + " --model NOSUCHTYPE=" + (dir / "m.json").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("no vType 'NOSUCHTYPE'"));
  // Ranges that used to run the whole demand or give NaN statistics are usage errors.
  for (const std::string bad : {"--end -5", "--end nan", "--share 1.5", "--seed -1"}) {
    r = RunAidaSumo("run -q -c " + kTraffic + " " + bad + " --out " + (dir / "out").string());
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "out/summary.json"));
}

// The bench times each variant in its own process, the variants in turn: every repetition pairs each model's
// time with the built-in run's. A model that a variant's process cannot load stops the bench with an error
// that names the variant and the file, and no results file.
TEST(AidaSumoCli, BenchPairsEveryVariantWithTheBuiltInRunAndNamesAFailingOne) {
  testing::TempDir dir;
  testing::WriteRandomMlpModel(dir / "m.json", 3);
  const std::string common = "bench --vehicles 40 --steps 20 --repetitions 2 --block-steps 5 --work " + (dir / "work").string() +
                             " --aida " + (dir / "m.json").string();
  testing::RunResult r = RunAidaSumo(common + " --out " + (dir / "bench.json").string());
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;  // 1: a target missed
  const nlohmann::json bench = ReadJsonFile(dir / "bench.json");
  EXPECT_EQ(bench["block_steps"].get<int>(), 5);
  ASSERT_EQ(bench["results"].size(), 3u);
  for (const nlohmann::json& v : bench["results"]) {
    const std::string name = v["variant"].get<std::string>();
    ASSERT_EQ(v["paired_ratios"].size(), 2u) << name;
    for (const nlohmann::json& ratio : v["paired_ratios"]) {
      EXPECT_TRUE(std::isfinite(ratio.get<double>()) && ratio.get<double>() > 0) << name;
      if (name == "sumo-idm") {
        EXPECT_EQ(ratio.get<double>(), 1.0);
      }
    }
    EXPECT_GT(v["best_us_per_vehicle_step"].get<double>(), 0) << name;
    EXPECT_LE(v["best_sumo_step_us"].get<double>(), v["best_us_per_vehicle_step"].get<double>()) << name;
  }
  std::ofstream(dir / "broken.json") << "{\"format_version\": 99}";
  r = RunAidaSumo(common + " --bc-rnn " + (dir / "broken.json").string() + " --out " + (dir / "broken-bench.json").string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("bc-rnn: "), HasSubstr("broken.json")));
  EXPECT_FALSE(fs::exists(dir / "broken-bench.json"));
}

// The rows of a CSV without its header, sorted (the order of vehicles within a step follows attach order).
std::vector<std::string> SortedRows(const fs::path& csv) {
  std::istringstream in(ReadWholeFile(csv));
  std::vector<std::string> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) rows.push_back(line);
  std::sort(rows.begin(), rows.end());
  return rows;
}

// Pixels of an uncompressed 24-bit BMP (as sumo-gui writes them): width, height and how many are within
// `tolerance` of `rgb`, and how many distinct colours there are.
struct BmpStats {
  int width = 0, height = 0;
  long matching = 0;
  std::size_t colours = 0;
};
BmpStats ReadBmp(const fs::path& path, std::array<int, 3> rgb, int tolerance) {
  const std::string data = ReadWholeFile(path);
  BmpStats s;
  if (data.size() < 54 || data.substr(0, 2) != "BM") return s;
  const auto u32 = [&](std::size_t at) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(data[at])) | static_cast<std::uint32_t>(static_cast<unsigned char>(data[at + 1])) << 8 |
           static_cast<std::uint32_t>(static_cast<unsigned char>(data[at + 2])) << 16 | static_cast<std::uint32_t>(static_cast<unsigned char>(data[at + 3])) << 24;
  };
  const std::uint32_t offset = u32(10);
  s.width = static_cast<int>(u32(18));
  s.height = std::abs(static_cast<std::int32_t>(u32(22)));
  const int bits = static_cast<unsigned char>(data[28]) | static_cast<unsigned char>(data[29]) << 8;
  const int bytes = bits / 8;
  const std::size_t stride = (static_cast<std::size_t>(s.width) * bytes + 3) / 4 * 4;
  std::set<std::uint32_t> colours;
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const std::size_t at = offset + y * stride + static_cast<std::size_t>(x) * bytes;
      if (at + 2 >= data.size()) return s;
      const int b = static_cast<unsigned char>(data[at]), g = static_cast<unsigned char>(data[at + 1]), r = static_cast<unsigned char>(data[at + 2]);
      colours.insert(static_cast<std::uint32_t>(r << 16 | g << 8 | b));
      if (std::abs(r - rgb[0]) <= tolerance && std::abs(g - rgb[1]) <= tolerance && std::abs(b - rgb[2]) <= tolerance) ++s.matching;
    }
  }
  s.colours = colours.size();
  return s;
}

// sumo-gui in this process under Xvfb: the model-driven cars are drawn in their model's colour, the
// screenshots are real images, and the agents drive exactly as in the headless run.
TEST(AidaSumoCli, GuiRunDrivesAsHeadlessAndShowsModelCars) {
  testing::TempDir dir;
  testing::WriteRandomMlpModel(dir / "mlp.json", 3);
  const std::string common = "run -q -c " + kTraffic + " --share 0.3 --share-model " + (dir / "mlp.json").string() + " --end 40 --seed 1 --fcd ";
  testing::RunResult r = RunAidaSumo(common + "--out " + (dir / "headless").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Follow the first model-driven car of the headless run, zoomed in so that cars are many pixels wide.
  const std::vector<std::string> headless = SortedRows(dir / "headless/controlled_fcd.csv");
  ASSERT_FALSE(headless.empty());
  const std::string first = ReadWholeFile(dir / "headless/controlled_fcd.csv");
  const std::size_t row = first.find('\n') + 1, comma = first.find(',', row) + 1;
  const std::string vehicle = first.substr(comma, first.find(',', comma) - comma);
  const testing::VirtualDisplay x_server;
  ASSERT_FALSE(x_server.display().empty()) << "Xvfb did not start";
  r = testing::RunProgram("DISPLAY=" + x_server.display() + " " + AIDA_SUMO_BINARY, common + "--out " +
                                          (dir / "gui").string() + " --gui --gui-track " + vehicle +
                                          " --gui-zoom 3000 --screenshot-every 10 --screenshot-format bmp --screenshot-dir " + (dir / "shots").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("gui: mlp drives the vehicles coloured rgb(228, 26, 28)"));
  EXPECT_EQ(SortedRows(dir / "gui/controlled_fcd.csv"), headless);
  const BmpStats shot = ReadBmp(dir / "shots/t000030.1.bmp", {228, 26, 28}, 3);
  EXPECT_GT(shot.width, 1000);  // the 1280-pixel window less its frame
  EXPECT_GT(shot.height, 500);
  EXPECT_GE(shot.colours, 3u);     // not blank: background, road and the model car at least (lane marks are the background white)
  EXPECT_GT(shot.matching, 100);   // the tracked model-driven car, in its model's colour
  // GUI options without --gui are refused.
  r = RunAidaSumo(common + "--gui-zoom 200 --out " + (dir / "nogui").string());
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("need --gui"));
}

// SIGTERM (or Ctrl-C) mid-run: the run stops at its next step, removes its temporary files and exits
// 128 + 15, with no summary claiming a finished run.
TEST(AidaSumoCli, TerminatedRunLeavesNoTemporaryFiles) {
  testing::TempDir dir;
  const fs::path out = dir / "out";
  const pid_t pid = testing::StartProgram(AIDA_SUMO_BINARY, "run -q -c " + kTraffic + " --end 3600 --out " + out.string(), (dir / "log.txt").string());
  ASSERT_GT(pid, 0);
  const auto has_temporary = [&] {
    if (!fs::exists(out)) return false;
    for (const auto& e : fs::directory_iterator(out)) {
      if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
    }
    return false;
  };
  for (int i = 0; i < 300 && !has_temporary(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(has_temporary()) << ReadWholeFile(dir / "log.txt");
  ::kill(pid, SIGTERM);
  EXPECT_EQ(testing::WaitProgram(pid), 128 + SIGTERM) << ReadWholeFile(dir / "log.txt");
  EXPECT_FALSE(has_temporary());
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_THAT(ReadWholeFile(dir / "log.txt"), HasSubstr("interrupted by signal 15"));
}

TEST(AidaSumoCli, ReplaysRecordedLeadsInSumo) {
  testing::TempDir dir;
  testing::WriteFollowingScene(dir.path());
  const std::string d = dir.path().string();
  testing::RunResult r = testing::RunProgram(AIDA_BINARY, "preprocess -q --map " + d + "/road.osm --tracks " + d +
                                                              "/vehicle_tracks_000.csv --out " + d + "/ds.aidads");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = testing::RunProgram(AIDA_BINARY, "train -q --model idm --k 3 --data " + d + "/ds.aidads --out " + d + "/idm.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunAidaSumo("replay --data " + d + "/ds.aidads --model " + d + "/idm.json --episodes 4 --out " + d + "/replay");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ADE IQM"));
  const nlohmann::json replay = ReadJsonFile(dir / "replay/replay.json");
  for (const auto& [group, g] : replay["results"]["idm"].items()) {
    EXPECT_GT(g["episodes"].get<int>(), 0) << group;
    EXPECT_LT(g["lead_max_error_m"].get<double>(), 0.01) << group;  // the lead replays its recording within 1 cm
    EXPECT_TRUE(std::isfinite(g["ade_iqm_m"].get<double>()));
  }
  // The same replay watched in sumo-gui (one GUI simulation for every group): each group gets its episodes,
  // the leads replay as exactly, and the deterministic parts agree with the headless run.
  const testing::VirtualDisplay x_server;
  ASSERT_FALSE(x_server.display().empty()) << "Xvfb did not start";
  r = testing::RunProgram("DISPLAY=" + x_server.display() + " " + AIDA_SUMO_BINARY, "replay --gui --data " + d +
                                          "/ds.aidads --model " + d + "/idm.json --episodes 4 --out " + d + "/replay-gui");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json gui = ReadJsonFile(dir / "replay-gui/replay.json");
  for (const auto& [group, g] : replay["results"]["idm"].items()) {
    EXPECT_EQ(gui["results"]["idm"][group]["episodes"], g["episodes"]) << group;
    EXPECT_LT(gui["results"]["idm"][group]["lead_max_error_m"].get<double>(), 0.01) << group;
  }
  r = RunAidaSumo("replay --gui --data " + d + "/ds.aidads --model " + d + "/idm.json --model " + d + "/idm.json --out " + d + "/two");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("--gui shows one model"));
}

}  // namespace
}  // namespace aida
