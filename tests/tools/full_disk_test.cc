// Issue 18: a full disk as --out (a small tmpfs mounted by the test; needs root, as CI runs, and skips
// otherwise) gives a clear error naming the file and the system's reason, a non-zero exit, and no half
// written file: what exists afterwards is whole, byte for byte the same as the run on a roomy disk.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/atomic_file.h"
#include "test_util/model_files.h"
#include "test_util/run_program.h"
#include "test_util/synthetic_road.h"

namespace aida {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
    disk_ = dir_ / "disk";
    fs::create_directories(disk_);
  }
  void TearDown() override {
    if (mounted_) ::umount2(disk_.c_str(), MNT_DETACH);
  }
  // Mounts a tmpfs of `bytes` (whole pages) at disk_; with `full`, fills it first.
  void Mount(long bytes, bool full) {
    const std::string options = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", disk_.c_str(), "tmpfs", 0, options.c_str()) != 0) {
      // Root without CAP_SYS_ADMIN (an unprivileged container) cannot mount: nothing to test here.
      if (errno == EPERM) GTEST_SKIP() << "mounting a tmpfs is not permitted here: " << std::strerror(errno);
      FAIL() << "mount tmpfs: " << std::strerror(errno);
    }
    mounted_ = true;
    if (full) {
      std::ofstream filler(disk_ / "filler", std::ios::binary);
      const std::string block(4096, 'x');
      while (filler.write(block.data(), block.size())) {
      }
    }
  }
  // The files under disk_ other than the filler; a temporary file among them is a failure.
  std::vector<fs::path> FilesOnDisk() const {
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(disk_)) {
      if (e.is_regular_file() && e.path().filename() != "filler") files.push_back(fs::relative(e.path(), disk_));
    }
    return files;
  }
  testing::TempDir dir_;
  fs::path disk_;
  bool mounted_ = false;
};

TEST_F(FullDisk, PreprocessAndTrainNameTheFileAndLeaveNothing) {
  testing::WriteFollowingScene(dir_.path());
  const std::string d = dir_.path().string();
  const std::string preprocess = "preprocess -q --map " + d + "/road.osm --tracks " + d + "/vehicle_tracks_000.csv --out ";
  ASSERT_EQ(testing::RunProgram(AIDA_BINARY, preprocess + d + "/ds.aidads").exit_code, 0);
  Mount(16 * 1024, /*full=*/false);  // the dataset is far larger
  if (IsSkipped() || HasFatalFailure()) return;
  testing::RunResult r = testing::RunProgram(AIDA_BINARY, preprocess + disk_.string() + "/ds.aidads");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr(disk_.string() + "/ds.aidads"));
  EXPECT_THAT(r.output, HasSubstr("No space left on device"));
  EXPECT_EQ(FilesOnDisk(), std::vector<fs::path>{});

  ::umount2(disk_.c_str(), 0);
  Mount(16 * 1024, /*full=*/true);
  if (IsSkipped() || HasFatalFailure()) return;
  r = testing::RunProgram(AIDA_BINARY, "train -q --model idm --data " + d + "/ds.aidads --k 3 --out " + disk_.string() + "/idm.json");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr(disk_.string() + "/idm.json"));
  EXPECT_THAT(r.output, HasSubstr("No space left on device"));
  EXPECT_EQ(FilesOnDisk(), std::vector<fs::path>{});
}

// A closed-loop run whose outputs fit only in part: it fails naming a file, and the files it did write
// are the roomy run's, byte for byte.
TEST_F(FullDisk, SumoRunKeepsOnlyWholeOutputs) {
  testing::WriteRandomMlpModel(dir_ / "mlp.json", 3);
  const std::string args = "run -q -c " + std::string(AIDA_SOURCE_DIR) + "/scenarios/merging_zs/traffic.sumocfg --share 0.3 --share-model " +
                           (dir_ / "mlp.json").string() + " --seed 2 --end 120 --fcd --out ";
  ASSERT_EQ(testing::RunProgram(AIDA_SUMO_BINARY, args + (dir_ / "roomy").string()).exit_code, 0);
  Mount(64 * 1024, /*full=*/false);
  if (IsSkipped() || HasFatalFailure()) return;
  const testing::RunResult r = testing::RunProgram(AIDA_SUMO_BINARY, args + (disk_ / "run").string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr(disk_.string() + "/run/"));
  EXPECT_THAT(r.output, ::testing::AnyOf(HasSubstr("No space left on device"), HasSubstr("disk full")));
  for (const fs::path& file : FilesOnDisk()) {
    EXPECT_EQ(file.string().find(".tmp."), std::string::npos) << file;
    if (file.filename() == "summary.json") continue;  // wall times differ
    EXPECT_EQ(ReadWholeFile(disk_ / file), ReadWholeFile(dir_ / "roomy" / file.lexically_relative("run"))) << file;
  }
}

}  // namespace
}  // namespace aida
