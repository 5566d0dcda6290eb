#include "common/job_pool.h"

#include <signal.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <map>

#include "core/child_process.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/progress.h"

namespace aida::cli {

std::vector<JobOutcome> RunJobs(const std::vector<Job>& jobs, int parallel, const std::string& label, bool progress) {
  using Clock = std::chrono::steady_clock;
  struct Running {
    std::size_t job;
    std::size_t command;
    Clock::time_point start;
  };
  std::vector<JobOutcome> outcomes(jobs.size());
  std::map<pid_t, Running> running;
  std::size_t next = 0, finished = 0;
  Progress bar(label, static_cast<long>(jobs.size()), "jobs", progress);
  const auto start_command = [&](std::size_t job, std::size_t command, Clock::time_point started) {
    running[SpawnWithLog(jobs[job].commands[command], jobs[job].log, /*append=*/true)] = {job, command, started};
  };
  const auto finish = [&](std::size_t job, Clock::time_point started) {
    outcomes[job].name = jobs[job].name;
    outcomes[job].wall_s = std::chrono::duration<double>(Clock::now() - started).count();
    ++finished;
    bar.Update(static_cast<long>(finished), (outcomes[job].ok ? "done: " : "FAILED: ") + jobs[job].name);
  };
  while (finished < jobs.size()) {
    while (next < jobs.size() && running.size() < static_cast<std::size_t>(std::max(parallel, 1))) {
      const std::size_t j = next++;
      std::filesystem::create_directories(jobs[j].log.parent_path());
      AIDA_ASSERT(!jobs[j].commands.empty(), "a job needs at least one command");
      start_command(j, 0, Clock::now());
    }
    if (running.empty()) continue;
    int wait_status = 0;
    const pid_t pid = ::waitpid(-1, &wait_status, 0);
    if (pid < 0 && errno != EINTR) AIDA_ASSERT(false, "waitpid failed with children running");
    if (InterruptRequested()) {
      // Stop the children too (they write their outputs atomically and leave no partial file) and wait.
      for (const auto& [child, r] : running) ::kill(child, SIGTERM);
      for (const auto& [child, r] : running) WaitForExit(child);
      ThrowIfInterrupted();
    }
    if (pid < 0) continue;
    const auto it = running.find(pid);
    if (it == running.end()) continue;  // not ours
    const Running r = it->second;
    running.erase(it);
    const int status = ExitStatusOf(wait_status);
    if (status == 0 && r.command + 1 < jobs[r.job].commands.size()) {
      start_command(r.job, r.command + 1, r.start);
      continue;
    }
    JobOutcome& o = outcomes[r.job];
    o.ok = status == 0;
    if (!o.ok) {
      o.failed_command = static_cast<int>(r.command);
      o.exit_status = status;
    }
    finish(r.job, r.start);
    if (o.ok && jobs[r.job].on_success) jobs[r.job].on_success(o.wall_s);
  }
  bar.Finish();
  return outcomes;
}

}  // namespace aida::cli
