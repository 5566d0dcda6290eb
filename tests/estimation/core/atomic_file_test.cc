#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "core/error.h"
#include "core/hash.h"

namespace aida {
namespace {

namespace fs = std::filesystem;

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("aida_atomic_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicFile, WritesAndCreatesParents) {
  const fs::path p = dir_ / "a" / "b" / "out.txt";
  WriteFileAtomically(p, [](std::ostream& o) { o << "hello"; });
  EXPECT_EQ(ReadWholeFile(p), "hello");
}

TEST_F(AtomicFile, FailedWriteLeavesPreviousContentAndNoTemporary) {
  const fs::path p = dir_ / "out.txt";
  WriteFileAtomically(p, [](std::ostream& o) { o << "old"; });
  EXPECT_THROW(WriteFileAtomically(p, [](std::ostream& o) {
                 o << "half";
                 throw std::runtime_error("boom");
               }),
               std::runtime_error);
  EXPECT_EQ(ReadWholeFile(p), "old");
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 1);
}

// The streaming writer: nothing at `path` changes until Commit; an uncommitted writer (a run that ended in
// an error) leaves the previous content and no temporary file.
TEST_F(AtomicFile, StreamingWriterReplacesOnlyOnCommit) {
  const fs::path p = dir_ / "rec" / "steps.csv";
  WriteFileAtomically(p, [](std::ostream& o) { o << "old"; });
  {
    AtomicFileWriter w;
    w.Open(p);
    w.stream() << "half";
    EXPECT_EQ(ReadWholeFile(p), "old");
  }
  EXPECT_EQ(ReadWholeFile(p), "old");
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(p.parent_path())) ++files;
  EXPECT_EQ(files, 1);
  AtomicFileWriter w;
  w.Open(p);
  w.stream() << "new";
  w.Commit();
  EXPECT_EQ(ReadWholeFile(p), "new");
  EXPECT_FALSE(w.is_open());
}

TEST_F(AtomicFile, StreamingWriterNamesAnUnwritablePath) {
  std::ofstream(dir_ / "blocker") << "file";  // a regular file where a directory is needed
  try {
    AtomicFileWriter blocked;
    blocked.Open(dir_ / "blocker" / "out.csv");
    FAIL() << "opened a file under a regular file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("blocker"), std::string::npos);
  }
}

TEST_F(AtomicFile, MissingFileNamesThePath) {
  try {
    ReadWholeFile(dir_ / "missing.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.csv"), std::string::npos);
  }
}

// What a SIGKILLed writer leaves (its pid is gone, or it is a zombie not yet reaped) is removed; a live
// writer's (this process, or a sleeping child) and other files are not.
TEST_F(AtomicFile, StaleTemporaryFilesOfDeadWritersAreRemoved) {
  const pid_t dead = ::fork();
  ASSERT_GE(dead, 0);
  if (dead == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(dead, nullptr, 0), dead);
  const pid_t zombie = ::fork();
  ASSERT_GE(zombie, 0);
  if (zombie == 0) ::_exit(0);
  siginfo_t exited{};
  ASSERT_EQ(::waitid(P_PID, static_cast<id_t>(zombie), &exited, WEXITED | WNOWAIT), 0);  // exited, not reaped
  const pid_t sleeper = ::fork();
  ASSERT_GE(sleeper, 0);
  if (sleeper == 0) {
    ::pause();
    ::_exit(0);
  }
  const auto touch = [](const fs::path& p) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << "partial";
  };
  const fs::path stale = dir_ / "runs" / "a" / ("model.json.tmp." + std::to_string(dead));
  const fs::path unreaped = dir_ / "runs" / "b" / ("online.csv.tmp." + std::to_string(zombie));
  const fs::path live = dir_ / ("report.md.tmp." + std::to_string(::getpid()));
  const fs::path sleeping = dir_ / ("seeds.csv.tmp." + std::to_string(sleeper));
  const fs::path other = dir_ / "notes.tmp.draft", whole = dir_ / "runs" / "a" / "model.json";
  for (const fs::path& p : {stale, unreaped, live, sleeping, other, whole}) touch(p);
  std::vector<fs::path> removed = RemoveStaleTemporaryFiles(dir_);
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<fs::path>{stale, unreaped}));
  for (const fs::path& p : {live, sleeping, other, whole}) EXPECT_TRUE(fs::exists(p)) << p;
  EXPECT_TRUE(RemoveStaleTemporaryFiles(dir_ / "missing").empty());
  ::kill(sleeper, SIGKILL);
  ::waitpid(sleeper, nullptr, 0);
  ::waitpid(zombie, nullptr, 0);
}

// Published FNV-1a 64 test vectors.
TEST(Fnv1a64, MatchesReferenceVectors) {
  Fnv1a64 empty;
  EXPECT_EQ(empty.hex(), "cbf29ce484222325");
  Fnv1a64 a;
  a.Update("a");
  EXPECT_EQ(a.hex(), "af63dc4c8601ec8c");
  Fnv1a64 foobar;
  foobar.Update("foobar");
  EXPECT_EQ(foobar.hex(), "85944171f73967e8");
}

}  // namespace
}  // namespace aida
