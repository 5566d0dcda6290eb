// Runs independent jobs as child processes, at most `parallel` at a time. A job is a list of commands run
// one after another (the next only when the previous exits 0), with stdout and stderr appended to the job's
// log file. Used by `aida paper` to train and evaluate models over seeds on all cores: separate processes,
// because one training run is single-threaded and a crash or an out-of-memory kill stays inside its job.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace aida::cli {

struct Job {
  std::string name;                               // shown in progress and errors, e.g. "aida seed 3"
  std::vector<std::vector<std::string>> commands; // argv of each command; argv[0] is an executable path
  std::filesystem::path log;                      // created (parents too) and appended to
  std::function<void(double wall_s)> on_success;  // runs in this process once every command exited 0
};

struct JobOutcome {
  std::string name;
  bool ok = false;
  int failed_command = -1;  // index of the command that failed, -1 when ok
  int exit_status = 0;      // its exit code, or 128 + signal when it was killed
  double wall_s = 0;
};

// Runs `jobs` with at most `parallel` (>= 1) children at once, in the given order, reporting progress with
// rate and ETA on stderr. A failed job does not stop the others. Outcomes are in the order of `jobs`.
std::vector<JobOutcome> RunJobs(const std::vector<Job>& jobs, int parallel, const std::string& label, bool progress);

}  // namespace aida::cli
