// Issue 19: `aida paper` and `aida sweep` on a real one-node Slurm (Debian's slurm-wlm and munge), started
// for each test under a temporary directory on loopback ports by tools/slurm/start-cluster.sh and stopped
// by PID afterwards. The Slurm executor must give exactly the local executor's numbers for the same seeds,
// resume after a task is cancelled, and report the cancelled task with its Slurm job id and log.
// Skipped (with the reason) only where a cluster cannot start: not root, or Slurm not installed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "core/atomic_file.h"
#include "test_util/run_program.h"
#include "test_util/synthetic_road.h"

namespace aida {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::RunResult;

RunResult RunAida(const std::string& args) { return testing::RunProgram(AIDA_BINARY, args); }
RunResult Shell(const std::string& command) { return testing::RunProgram("/bin/sh", "-c '" + command + "'"); }

bool Installed(const std::string& program) { return Shell("command -v " + program).exit_code == 0; }

class SlurmCluster : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "starting slurmd needs root";
    for (const char* p : {"munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel"}) {
      if (!Installed(p)) GTEST_SKIP() << p << " is not installed (bash tools/install-deps.sh installs slurm-wlm and munge)";
    }
    cluster_ = dir_ / "cluster";
    // Loopback only, as every test here: where the host name does not resolve to 127.x the daemons would
    // listen on every interface, and the script refuses to start them.
    const RunResult r = testing::RunProgram("SLURM_LOOPBACK_ONLY=1 bash", std::string(AIDA_SOURCE_DIR) + "/tools/slurm/start-cluster.sh " + cluster_.string());
    if (r.exit_code != 0 && r.output.find("cannot bind loopback-only") != std::string::npos) GTEST_SKIP() << r.output;
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ::setenv("SLURM_CONF", (cluster_ / "etc/slurm.conf").c_str(), 1);
    started_ = true;
  }
  void TearDown() override {
    if (!started_) return;
    const RunResult r = testing::RunProgram("bash", std::string(AIDA_SOURCE_DIR) + "/tools/slurm/stop-cluster.sh " + cluster_.string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    ::unsetenv("SLURM_CONF");
    // Every daemon this test started is gone (stopped by its PID).
    for (const char* daemon : {"munged", "slurmctld", "slurmd"}) {
      std::ifstream pid_file(cluster_ / "run" / (std::string(daemon) + ".pid"));
      pid_t pid = 0;
      if (pid_file >> pid && pid > 0) {
        EXPECT_NE(::kill(pid, 0), 0) << daemon << " (pid " << pid << ") still runs";
      }
    }
  }

  // The dataset of the scripted following scene, preprocessed once per test.
  std::string Dataset() {
    testing::WriteFollowingScene(dir_.path());
    const std::string d = dir_.path().string();
    const RunResult r = RunAida("preprocess -q --map " + d + "/road.osm --tracks " + d + "/vehicle_tracks_000.csv --out " + d + "/ds.aidads");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return d + "/ds.aidads";
  }

  // Waits until no job of this cluster is pending or running.
  void WaitForEmptyQueue() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
    while (!Shell("squeue -h -t PD,R,CG").output.empty() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }

  testing::TempDir dir_;
  fs::path cluster_;
  bool started_ = false;
};

// seeds.csv without its last column (wall_s, the one that may differ between runs).
std::string ResultsOf(const fs::path& seeds_csv) {
  std::istringstream in(ReadWholeFile(seeds_csv));
  std::string out;
  for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

TEST_F(SlurmCluster, PaperOnSlurmEqualsLocalAndResumesAfterACancelledTask) {
  const std::string data = Dataset(), d = dir_.path().string();
  const auto paper = [&](const std::string& out, const std::string& executor) {
    return "paper --quick --seeds 2 --epochs 3 --episodes 4 --samples 5 --jobs 2 --data " + data + " --out " + d + "/" + out + " --executor " + executor;
  };
  RunResult r = RunAida(paper("local", "local") + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunAida(paper("slurm", "slurm"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("submitted to Slurm as 'aida-paper-"));
  EXPECT_THAT(r.output, HasSubstr("1 discretisation task(s) (array "));
  EXPECT_THAT(r.output, HasSubstr("8 models task(s) (array "));
  EXPECT_THAT(r.output, HasSubstr("tasks/s"));  // progress with its rate
  EXPECT_EQ(ResultsOf(dir_ / "slurm/seeds.csv"), ResultsOf(dir_ / "local/seeds.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "slurm/report.md"));
  EXPECT_TRUE(fs::exists(dir_ / "slurm/runs/aida/seed1/done.json"));

  // One task cancelled while it runs: the run fails naming it, the rerun submits only what is not done.
  const pid_t submitter = testing::StartProgram(AIDA_BINARY, paper("cancelled", "slurm"), d + "/cancelled.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  const auto state_of = [&](const std::string& id) {
    std::smatch m;
    const std::string all = Shell("squeue -h -r -t all -o \"%i|%T\"").output;
    return std::regex_search(all, m, std::regex("(^|\n)" + id + "\\|([A-Z_]+)")) ? m[2].str() : std::string();
  };
  // While that submission is queued, no other run may work in its --out (locally or on Slurm).
  while (!fs::exists(dir_ / "cancelled/slurm/models.jobs.json") && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r = RunAida(paper("cancelled", "local") + " -q");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("a Slurm submission into it is still running"));
  // A running task of the models' array (sbatch --comment names each array's stage); one that ends before
  // the cancel reaches it is not counted, and the next running one is taken.
  std::string task;
  while (task.empty() && std::chrono::steady_clock::now() < deadline) {
    std::smatch m;
    const std::string running = Shell("squeue -h -r -t R -o \"%i|%k\"").output;
    if (std::regex_search(running, m, std::regex("([0-9]+_[0-9]+)\\|aida models"))) {
      Shell("scancel " + m[1].str());
      std::string state = state_of(m[1].str());
      for (int i = 0; i < 50 && (state == "RUNNING" || state == "COMPLETING"); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        state = state_of(m[1].str());
      }
      if (state == "CANCELLED") task = m[1].str();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_FALSE(task.empty()) << ReadWholeFile(d + "/cancelled.log");
  EXPECT_EQ(testing::WaitProgram(submitter), 3);
  const std::string log = ReadWholeFile(d + "/cancelled.log");
  EXPECT_THAT(log, HasSubstr("Slurm job " + task + " CANCELLED"));
  EXPECT_FALSE(fs::exists(dir_ / "cancelled/report.md"));  // the aggregation did not run (its dependency failed)
  // The cancel can reach a task after it wrote its done.json: then its result is kept and said to be.
  const bool cancelled_after_done = log.find("Slurm job " + task + " CANCELLED after its done.json was written") != std::string::npos;
  if (cancelled_after_done) {
    EXPECT_THAT(log, HasSubstr("ended CANCELLED (DependencyNeverSatisfied)"));
  } else {
    EXPECT_THAT(log, HasSubstr("/log.txt; Slurm output: "));
  }
  WaitForEmptyQueue();
  r = RunAida(paper("cancelled", "slurm") + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  if (!cancelled_after_done) {
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.output, m, std::regex("0 discretisation task\\(s\\), ([0-9]+) models task\\(s\\)"))) << r.output;
    EXPECT_GE(std::stoi(m[1].str()), 1);
    EXPECT_LT(std::stoi(m[1].str()), 8);
  }
  EXPECT_EQ(ResultsOf(dir_ / "cancelled/seeds.csv"), ResultsOf(dir_ / "local/seeds.csv"));
  // Everything done: a further rerun submits nothing and aggregates in place.
  r = RunAida(paper("cancelled", "slurm") + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("every job is done (9 reused); aggregating here"));
}

TEST_F(SlurmCluster, TwoAxisSweepOnSlurmEqualsLocalAndAggregatesAfterNoWait) {
  const std::string data = Dataset(), d = dir_.path().string();
  {
    std::ofstream spec(dir_ / "sweep.json");
    spec << R"({"datasets": {"scene": ")" << data << R"("}, "models": ["bc-mlp", "aida"], "seeds": 2,
               "train": {"--epochs": [2, 3], "aida": {"--lambda": [0.5]}}, "evaluate": {"episodes": 4, "samples": 5}})";
  }
  const std::string sweep = "sweep --spec " + d + "/sweep.json --jobs 2 --out " + d + "/";
  RunResult r = RunAida(sweep + "local -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("9 job(s): 1 discretisation(s), 8 training run(s), 0 SUMO run(s)"));
  r = RunAida(sweep + "slurm -q --executor slurm");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadWholeFile(dir_ / "slurm/results.csv"), ReadWholeFile(dir_ / "local/results.csv"));
  // The axis under a model's name is that model's only.
  const std::string results = ReadWholeFile(dir_ / "local/results.csv");
  EXPECT_THAT(results, HasSubstr("train,scene,aida,epochs=2;lambda=0.5,0,"));
  EXPECT_THAT(results, HasSubstr("train,scene,bc-mlp,epochs=2,0,"));
  EXPECT_TRUE(fs::exists(dir_ / "slurm/figures/train_epochs_mae_iqm_mps2_dense.png") ||
              fs::exists(dir_ / "slurm/figures/train_epochs_mae_iqm_mps2_sparse.png"));

  // --no-wait returns after submitting; once the cluster is done, the same command aggregates locally.
  r = RunAida(sweep + "nowait -q --executor slurm --no-wait");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--no-wait: follow with `squeue -n aida-sweep-"));
  WaitForEmptyQueue();
  r = RunAida(sweep + "nowait -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("9 jobs (9 reused)"));
  EXPECT_EQ(ReadWholeFile(dir_ / "nowait/results.csv"), ReadWholeFile(dir_ / "local/results.csv"));
}

TEST_F(SlurmCluster, BadSlurmOptionsAreRefusedBeforeAnyWork) {
  const std::string data = Dataset(), d = dir_.path().string();
  RunResult r = RunAida("paper --quick --data " + data + " --out " + d + "/p --no-wait");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--no-wait"));
  r = RunAida("paper --quick --data " + data + " --out " + d + "/p --executor pbs");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = RunAida("paper --quick --data " + data + " --out " + d + "/p --executor slurm --slurm-cpus 0");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // sbatch refuses an unknown partition: the error names sbatch and what it said; no report is written.
  r = RunAida("paper --quick --data " + data + " --out " + d + "/p --executor slurm --slurm-partition nosuchpartition");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sbatch"));
  EXPECT_FALSE(fs::exists(dir_ / "p/report.md"));
}

}  // namespace
}  // namespace aida
