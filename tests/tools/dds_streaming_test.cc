// Belief streaming with real processes over loopback (the shipped Cyclone configuration): aida-sumo
// publishes, aida-monitor subscribes. A stopped or killed monitor must not slow the simulation, a late
// monitor still learns the metadata, loss shows in the sequence numbers, DDS off changes nothing, and
// incompatible QoS or a malformed configuration is reported.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "core/atomic_file.h"
#include "core/json_file.h"
#include "test_util/model_files.h"
#include "test_util/run_program.h"
#include "test_util/synthetic_road.h"

namespace aida {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kSumo = AIDA_SUMO_BINARY, kMonitor = AIDA_MONITOR_BINARY;
const std::string kTraffic = std::string(AIDA_SOURCE_DIR) + "/scenarios/merging_zs/traffic.sumocfg";

// Each test its own domain, so parallel test processes never see each other.
int Domain(int k) { return 20 + 10 * (::getpid() % 15) + k; }

class DdsStreaming : public ::testing::Test {
 protected:
  void SetUp() override {
    ::unsetenv("CYCLONEDDS_URI");  // the programs fall back to the shipped loopback configuration
    testing::WriteRandomMlpModel(dir_ / "mlp.json", 5);
  }
  // A mixed-traffic run with a third of the cars model-driven, `end_s` simulated seconds.
  std::string RunArgs(int domain, double end_s, const std::string& out, bool dds = true, const std::string& extra = "") const {
    return "run -q -c " + kTraffic + " --share 0.35 --share-model " + (dir_ / "mlp.json").string() + " --seed 2 --end " +
           std::to_string(end_s) + " --fcd --out " + out + (dds ? " --dds --dds-domain " + std::to_string(domain) : "") + extra;
  }
  static double WallOf(const fs::path& summary) { return ReadJsonFile(summary)["wall_s"].get<double>(); }
  testing::TempDir dir_;
};

TEST_F(DdsStreaming, MonitorReceivesStepsAndLateJoinerGetsMetadata) {
  const int domain = Domain(0);
  const pid_t sim = testing::StartProgram(kSumo, RunArgs(domain, 3600, (dir_ / "sim").string()), (dir_ / "sim.log").string());
  std::this_thread::sleep_for(3s);  // the model and run info were published well before the monitor exists
  const testing::RunResult mon = testing::RunProgram(
      kMonitor, "-q --domain " + std::to_string(domain) + " --duration 4 --record " + (dir_ / "rec").string());
  EXPECT_EQ(mon.exit_code, 0) << mon.output;
  ::kill(sim, SIGTERM);
  testing::WaitProgram(sim);
  const nlohmann::json summary = ReadJsonFile(dir_ / "rec/summary.json");
  EXPECT_GT(summary["received"].get<long>(), 500);
  const nlohmann::json models = ReadJsonFile(dir_ / "rec/models.json");
  ASSERT_EQ(models.size(), 1u);  // transient-local: a late monitor still learns the model
  EXPECT_EQ(models[0]["model_type"], "bc-mlp");
  EXPECT_EQ(models[0]["num_actions"].get<int>(), 3);
  EXPECT_THAT(ReadJsonFile(dir_ / "rec/run.json")["scenario"].get<std::string>(), HasSubstr("traffic.sumocfg"));
  EXPECT_THAT(ReadWholeFile(dir_ / "rec/steps.csv"), HasSubstr(",0,"));  // model id 0 on the samples
  // A recorded vehicle plots as heat maps.
  const std::string steps = ReadWholeFile(dir_ / "rec/steps.csv");
  const std::size_t line = steps.find('\n') + 1;
  const std::size_t a = steps.find(',', line) + 1;
  const std::string vehicle = steps.substr(a, steps.find(',', a) - a);
  const testing::RunResult plot = testing::RunProgram(
      kMonitor, "plot --record " + (dir_ / "rec").string() + " --vehicle " + vehicle + " --out " + (dir_ / "v.png").string());
  EXPECT_EQ(plot.exit_code, 0) << plot.output;
  EXPECT_EQ(ReadWholeFile(dir_ / "v.png").substr(1, 3), "PNG");

  // A recording whose belief is not a probability (nan) is an input error naming the line, not a crash.
  std::filesystem::copy(dir_ / "rec", dir_ / "rec-bad", std::filesystem::copy_options::recursive);
  const std::string header = steps.substr(0, line - 1);
  std::size_t column = 0;
  for (std::size_t at = 0; at < header.find("belief"); ++at) column += header[at] == ',' ? 1 : 0;
  std::size_t field = line;
  for (std::size_t c = 0; c < column; ++c) field = steps.find(',', field) + 1;
  std::string bad = steps;
  bad.replace(field, steps.find(',', field) - field, "nan");
  WriteFileAtomically(dir_ / "rec-bad/steps.csv", [&](std::ostream& os) { os << bad; });
  const std::string bad_vehicle = bad.substr(a, bad.find(',', a) - a);
  const testing::RunResult bad_plot = testing::RunProgram(
      kMonitor, "plot --record " + (dir_ / "rec-bad").string() + " --vehicle " + bad_vehicle + " --out " + (dir_ / "bad.png").string());
  EXPECT_EQ(bad_plot.exit_code, 3) << bad_plot.output;
  EXPECT_THAT(bad_plot.output, HasSubstr("steps.csv:2: field 'belief'"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "bad.png"));
}

// The same run with a monitor that keeps up (the baseline: the publisher then serialises and sends every
// sample), one stopped with SIGSTOP for 15 s, one killed with SIGKILL, and no monitor at all.
class MonitoredRun {
 public:
  MonitoredRun(const testing::TempDir& dir, const std::string& name, int domain) : dir_(dir), name_(name) {
    monitor_ = testing::StartProgram(kMonitor, "-q --domain " + std::to_string(domain) + " --record " + (dir / name).string() + "-rec",
                                     (dir / (name + "-monitor.log")).string());
    std::this_thread::sleep_for(1s);  // discovery
  }
  pid_t monitor() const { return monitor_; }
  // Ends the monitor (SIGTERM: it writes its summary), unless it was killed.
  int Finish() {
    ::kill(monitor_, SIGCONT);
    ::kill(monitor_, SIGTERM);
    return testing::WaitProgram(monitor_);
  }

 private:
  const testing::TempDir& dir_;
  std::string name_;
  pid_t monitor_ = -1;
};

TEST_F(DdsStreaming, StoppedOrKilledMonitorDoesNotSlowTheSimulation) {
  const int domain = Domain(1);
  constexpr double kEnd_s = 3600;  // about 20 s of wall time here
  const auto run = [&](const std::string& name) {
    const pid_t sim =
        testing::StartProgram(kSumo, RunArgs(domain, kEnd_s, (dir_ / name).string()), (dir_ / (name + ".log")).string());
    return sim;
  };
  // Baseline: a live monitor.
  MonitoredRun live(dir_, "live", domain);
  EXPECT_EQ(testing::WaitProgram(run("with_live")), 0);
  EXPECT_EQ(live.Finish(), 0);
  const double live_s = WallOf(dir_ / "with_live/summary.json");
  // A run `name` whose monitor is stopped (SIGSTOP) `after` into it for `pause`, then continued; the
  // run's exit status, with the monitor given 1 s to drain before it finishes.
  const auto run_with_paused_monitor = [&](const std::string& name, MonitoredRun& monitor, std::chrono::seconds after,
                                           std::chrono::seconds pause) {
    const pid_t sim = run(name);
    std::this_thread::sleep_for(after);
    ::kill(monitor.monitor(), SIGSTOP);
    std::this_thread::sleep_for(pause);
    ::kill(monitor.monitor(), SIGCONT);
    const int status = testing::WaitProgram(sim);
    std::this_thread::sleep_for(1s);
    return status;
  };
  // Stopped for 15 s, starting 1 s into the run; it resumes while the run still publishes.
  MonitoredRun stopped(dir_, "stopped", domain);
  EXPECT_EQ(run_with_paused_monitor("with_stopped", stopped, 1s, 15s), 0) << ReadWholeFile(dir_ / "with_stopped.log");
  EXPECT_EQ(stopped.Finish(), 0) << ReadWholeFile(dir_ / "stopped-monitor.log");
  const double stopped_s = WallOf(dir_ / "with_stopped/summary.json");
  // Killed 2 s into the run.
  MonitoredRun killed(dir_, "killed", domain);
  const pid_t sim2 = run("with_killed");
  std::this_thread::sleep_for(2s);
  ::kill(killed.monitor(), SIGKILL);
  testing::WaitProgram(killed.monitor());
  EXPECT_EQ(testing::WaitProgram(sim2), 0) << ReadWholeFile(dir_ / "with_killed.log");
  const double killed_s = WallOf(dir_ / "with_killed/summary.json");
  // No monitor: DDS has no reader to send to.
  ASSERT_EQ(testing::RunProgram(kSumo, RunArgs(domain, kEnd_s, (dir_ / "alone").string())).exit_code, 0);
  std::printf("simulation wall time: live monitor %.2f s, stopped %.2f s, killed %.2f s, none %.2f s\n", live_s, stopped_s, killed_s,
              WallOf(dir_ / "alone/summary.json"));
  // Wall times drift up to 2x on a shared machine within one test, so the check is what publishing cost the
  // simulation thread, as a share of its own wall time (a write that blocked on the stopped or dead reader
  // would show here), and that the writer thread kept up (no step dropped: a blocked writer drops).
  const auto dds_of = [&](const std::string& name) { return ReadJsonFile(dir_ / name / "summary.json")["dds"]; };
  const double live_share = dds_of("with_live")["simulation_thread_share"].get<double>();
  for (const char* name : {"with_stopped", "with_killed"}) {
    const nlohmann::json dds = dds_of(name);
    std::printf("%s: publishing %.3f %% of the simulation thread (live monitor %.3f %%), %ld of %ld samples dropped\n", name,
                100 * dds["simulation_thread_share"].get<double>(), 100 * live_share, dds["dropped_samples"].get<long>(),
                dds["step_samples"].get<long>());
    EXPECT_LT(dds["simulation_thread_share"].get<double>(), 2 * live_share + 0.01) << name;
    EXPECT_LT(dds["dropped_samples"].get<double>(), 0.001 * dds["step_samples"].get<double>()) << name;
    EXPECT_GT(dds["step_samples"].get<long>(), 10000) << name;
  }
  EXPECT_GT(ReadJsonFile(dir_ / "stopped-rec/summary.json")["received"].get<long>(), 0);
  // A monitor paused for 3 s in the middle of a run misses samples: visible as gaps in the sequence numbers.
  MonitoredRun paused(dir_, "paused", domain);
  EXPECT_EQ(run_with_paused_monitor("with_paused", paused, 3s, 3s), 0) << ReadWholeFile(dir_ / "with_paused.log");
  EXPECT_EQ(paused.Finish(), 0);
  const nlohmann::json rec = ReadJsonFile(dir_ / "paused-rec/summary.json");
  EXPECT_GT(rec["received"].get<long>(), 0);
  EXPECT_GT(rec["lost"].get<long>(), 0);
  // The live monitor kept up with (nearly) every sample it could see.
  const nlohmann::json kept = ReadJsonFile(dir_ / "live-rec/summary.json");
  EXPECT_LT(kept["lost"].get<double>(), 0.01 * kept["received"].get<double>());
  // The simulation itself is the same with and without monitors.
  EXPECT_EQ(ReadWholeFile(dir_ / "alone/controlled_fcd.csv"), ReadWholeFile(dir_ / "with_killed/controlled_fcd.csv"));
  EXPECT_EQ(ReadWholeFile(dir_ / "alone/controlled_fcd.csv"), ReadWholeFile(dir_ / "with_stopped/controlled_fcd.csv"));
}

TEST_F(DdsStreaming, DisabledStreamingChangesNothing) {
  ASSERT_EQ(testing::RunProgram(kSumo, RunArgs(Domain(2), 120, (dir_ / "on").string())).exit_code, 0);
  ASSERT_EQ(testing::RunProgram(kSumo, RunArgs(Domain(2), 120, (dir_ / "off").string(), false)).exit_code, 0);
  EXPECT_EQ(ReadWholeFile(dir_ / "on/controlled_fcd.csv"), ReadWholeFile(dir_ / "off/controlled_fcd.csv"));
}

TEST_F(DdsStreaming, IncompatibleQosAndMalformedConfigurationAreReported) {
  const int domain = Domain(3);
  const pid_t sim = testing::StartProgram(kSumo, RunArgs(domain, 900, (dir_ / "sim").string()), (dir_ / "sim.log").string());
  const testing::RunResult mon = testing::RunProgram(kMonitor, "-q --reliable-steps --duration 4 --domain " + std::to_string(domain));
  ::kill(sim, SIGTERM);
  testing::WaitProgram(sim);
  EXPECT_NE(mon.exit_code, 0);
  EXPECT_THAT(mon.output, HasSubstr("incompatible QoS on topic aida/agent_step"));
  EXPECT_THAT(mon.output, HasSubstr("RELIABILITY"));

  WriteFileAtomically(dir_ / "bad.xml", [](std::ostream& os) { os << "<CycloneDDS><Domain><General><Interfaces>"; });
  ::setenv("CYCLONEDDS_URI", ("file://" + (dir_ / "bad.xml").string()).c_str(), 1);
  const testing::RunResult bad = testing::RunProgram(kSumo, RunArgs(domain, 10, (dir_ / "bad").string()));
  ::unsetenv("CYCLONEDDS_URI");
  EXPECT_EQ(bad.exit_code, 3) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("Cyclone DDS"));
}

// The Frenet simulator of the online evaluation publishes the same topics.
TEST_F(DdsStreaming, FrenetSimulatorPublishesToo) {
  const int domain = Domain(4);
  testing::WriteFollowingScene(dir_.path());
  const std::string d = dir_.path().string(), aida = AIDA_BINARY;
  ASSERT_EQ(testing::RunProgram(aida, "preprocess -q --map " + d + "/road.osm --tracks " + d + "/vehicle_tracks_000.csv --out " + d +
                                          "/ds.aidads").exit_code, 0);
  ASSERT_EQ(testing::RunProgram(aida, "train -q --model idm --k 3 --data " + d + "/ds.aidads --out " + d + "/idm.json").exit_code, 0);
  const pid_t mon = testing::StartProgram(kMonitor, "-q --duration 8 --domain " + std::to_string(domain) + " --record " + d + "/rec",
                                          d + "/mon.log");
  std::this_thread::sleep_for(2s);
  const testing::RunResult r = testing::RunProgram(aida, "evaluate online --dds --dds-wait 5 --dds-domain " + std::to_string(domain) +
                                                             " --episodes 4 --data " + d + "/ds.aidads --model " + d + "/idm.json --out " + d + "/eval");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(testing::WaitProgram(mon), 0) << ReadWholeFile(dir_ / "mon.log");
  EXPECT_GT(ReadJsonFile(dir_ / "rec/summary.json")["received"].get<long>(), 50);
  EXPECT_THAT(ReadWholeFile(dir_ / "rec/events.csv"), HasSubstr(",attach,idm/"));
  EXPECT_EQ(ReadJsonFile(dir_ / "rec/models.json")[0]["model_type"], "idm");
}

}  // namespace
}  // namespace aida
