// LockstepChild: runs in child processes, stepped in turn by the parent; a child's error or death reaches
// the parent as an exception naming the run.
#include "lockstep_child.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <cerrno>
#include <stdexcept>

namespace aida::sumo_cli {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// Counts the steps it was given; a block's vehicle_steps is its run's total so far times `weight`.
class CountingRun final : public SteppedRun {
 public:
  explicit CountingRun(long weight) : weight_(weight) {}
  BlockCost Advance(int steps) override {
    total_ += steps;
    BlockCost c;
    c.vehicle_steps = total_ * weight_;
    c.timed_us = 1;
    return c;
  }
  BlockCost Finish() override {
    BlockCost c;
    c.samples = total_;
    return c;
  }

 private:
  long weight_, total_ = 0;
};

long g_made_in_this_process = 0;

TEST(LockstepChild, RunsKeepTheirOwnStateAndAnswerInTurn) {
  LockstepChild a("a", [] {
    ++g_made_in_this_process;
    return std::make_unique<CountingRun>(1);
  });
  LockstepChild b("b", [] { return std::make_unique<CountingRun>(100); });
  a.WaitReady();
  b.WaitReady();
  EXPECT_EQ(g_made_in_this_process, 0);  // made in the child's address space
  EXPECT_EQ(a.Advance(3).vehicle_steps, 3);
  EXPECT_EQ(b.Advance(2).vehicle_steps, 200);
  EXPECT_EQ(a.Advance(4).vehicle_steps, 7);
  EXPECT_EQ(b.Advance(1).vehicle_steps, 300);
  EXPECT_EQ(a.Finish().samples, 7);
  EXPECT_EQ(b.Finish().samples, 3);
  EXPECT_THROW(a.Advance(0), std::invalid_argument);
}

TEST(LockstepChild, AnErrorInTheChildIsThrownWithTheRunsName) {
  LockstepChild c("aida", []() -> std::unique_ptr<SteppedRun> { throw std::runtime_error("model.json: unknown version 9"); });
  try {
    c.WaitReady();
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "aida: model.json: unknown version 9");
  }
}

class DyingRun final : public SteppedRun {
 public:
  BlockCost Advance(int) override {
    ::raise(SIGKILL);
    return {};
  }
  BlockCost Finish() override { return {}; }
};

TEST(LockstepChild, AChildThatDiesIsReportedAndReaped) {
  {
    LockstepChild c("bc-rnn", [] { return std::make_unique<DyingRun>(); });
    c.WaitReady();
    try {
      c.Advance(1);
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), AllOf(HasSubstr("bc-rnn"), HasSubstr("status 137")));  // 128 + SIGKILL
    }
    // An unfinished child is killed and reaped when its handle goes.
    LockstepChild idle("idle", [] { return std::make_unique<CountingRun>(1); });
    idle.WaitReady();
  }
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
  EXPECT_EQ(errno, ECHILD);
}

}  // namespace
}  // namespace aida::sumo_cli
