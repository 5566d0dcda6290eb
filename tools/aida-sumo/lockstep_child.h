// Runs that take turns: each in a child process of its own (libsumo holds one simulation per process), stepped
// by the parent a block of steps at a time. Timing several simulations whole, one after another, gives each a
// different machine: this VM's speed changes by up to 2x within seconds (other guests). Blocks of a few tens
// of milliseconds, the runs' in turn, put every run on nearly the same machine, so the ratio of their times
// is the ratio of their costs. Only one process computes at a time (the others wait on their socket).
#pragma once

#include <sys/types.h>

#include <functional>
#include <memory>
#include <string>

namespace aida::sumo_cli {

// The controller's phases a block's cost is split into (sumo::ControllerTimes' fields, in their order).
inline constexpr int kControllerPhases = 5;

// What a block of steps cost, as the child measured it. Counters of a publisher are its totals so far.
struct BlockCost {
  double timed_us = 0;      // wall time of the timed part of the steps
  double sumo_step_us = 0;  // of which within SUMO's own step
  double controller_us[kControllerPhases] = {};  // of which in the controller's phases
  long vehicle_steps = 0;   // vehicles summed over the steps
  long samples = 0, dropped_samples = 0, payload_bytes = 0;
};

// The run a child owns: made in the child, advanced on the parent's word.
class SteppedRun {
 public:
  virtual ~SteppedRun() = default;
  virtual BlockCost Advance(int steps) = 0;
  // After the last block: whatever the run still has to settle (a publisher's last writes), its final counters.
  virtual BlockCost Finish() = 0;
};

class LockstepChild {
 public:
  // Forks a child that makes its run with `make` and then waits for the parent's blocks. Flush stdio before:
  // the child never returns into the parent's code and leaves with _exit. The child dies with the parent
  // (PR_SET_PDEATHSIG).
  LockstepChild(std::string name, std::function<std::unique_ptr<SteppedRun>()> make);
  LockstepChild(const LockstepChild&) = delete;
  LockstepChild& operator=(const LockstepChild&) = delete;
  // Kills a child not yet finished and reaps it.
  ~LockstepChild();

  // Waits until the child's run is made. Throws std::runtime_error naming the run with the child's error
  // (an exception it caught, or how it died), as Advance and Finish do.
  void WaitReady();
  BlockCost Advance(int steps);
  BlockCost Finish();
  const std::string& name() const { return name_; }

 private:
  BlockCost Request(int steps);
  std::string name_;
  pid_t pid_ = -1;
  int socket_ = -1;
};

}  // namespace aida::sumo_cli
