#include "core/child_process.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"

namespace aida {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ChildProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("aida_child_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// The state letter of /proc/<pid>/stat ('Z' zombie, 'S' sleeping, ...), or 0 when the process is gone.
char ProcessState(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return 0;
  const std::size_t close = line.rfind(')');
  return close == std::string::npos || close + 2 >= line.size() ? 0 : line[close + 2];
}

TEST_F(ChildProcess, RunsWithItsOutputInTheLogAndReportsTheExitCode) {
  const fs::path log = dir_ / "log.txt";
  EXPECT_EQ(WaitForExit(SpawnWithLog({"sh", "-c", "echo out; echo err >&2; exit 3"}, log, false)), 3);
  EXPECT_EQ(ReadWholeFile(log), "out\nerr\n");
  EXPECT_EQ(WaitForExit(SpawnWithLog({"sh", "-c", "echo again"}, log, true)), 0);
  EXPECT_EQ(ReadWholeFile(log), "out\nerr\nagain\n");
  EXPECT_EQ(WaitForExit(SpawnWithLog({"sh", "-c", "kill -9 $$"}, log, false)), 128 + SIGKILL);
}

TEST_F(ChildProcess, AMissingProgramOrAnUnwritableLogIsAnErrorNamingIt) {
  try {
    SpawnWithLog({"/no/such/program"}, dir_ / "log.txt", false);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/no/such/program"));
    EXPECT_THAT(e.what(), HasSubstr("exec"));
  }
  try {
    SpawnWithLog({"true"}, dir_ / "no-such-dir" / "log.txt", false);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no-such-dir/log.txt"));
  }
}

// A killed parent takes its children with it (SIGKILL), so no orphan keeps writing a rerun's outputs.
TEST_F(ChildProcess, ChildrenEndWhenTheirParentIsKilled) {
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t parent = ::fork();
  ASSERT_GE(parent, 0);
  if (parent == 0) {
    ::close(pipe_fds[0]);
    const pid_t child = SpawnWithLog({"sleep", "60"}, dir_ / "sleep.log", false);
    [[maybe_unused]] const ssize_t n = ::write(pipe_fds[1], &child, sizeof child);
    ::pause();
    ::_exit(0);
  }
  ::close(pipe_fds[1]);  // so the read below ends if the intermediate dies before it writes
  pid_t child = 0;
  const ssize_t got = ::read(pipe_fds[0], &child, sizeof child);
  ::close(pipe_fds[0]);
  if (got != static_cast<ssize_t>(sizeof child)) ::kill(parent, SIGKILL);
  ASSERT_EQ(got, static_cast<ssize_t>(sizeof child));
  ASSERT_NE(ProcessState(child), 0);
  ::kill(parent, SIGKILL);
  EXPECT_EQ(WaitForExit(parent), 128 + SIGKILL);
  // Gone or a zombie (reaped by whoever adopted it) within 5 s; sleep 60 would still be sleeping.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (ProcessState(child) != 0 && ProcessState(child) != 'Z' && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const char state = ProcessState(child);
  EXPECT_TRUE(state == 0 || state == 'Z') << "child " << child << " is still running (state " << state << ")";
  if (state != 0 && state != 'Z') ::kill(child, SIGKILL);
}

}  // namespace
}  // namespace aida
