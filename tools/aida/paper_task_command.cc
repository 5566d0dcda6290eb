// `aida paper-task --jobs FILE --index I` (hidden): runs job I of a jobs file written by `aida paper` or
// `aida sweep` for a Slurm array (common/slurm.h) and, when every command exited 0, writes the job's
// done.json itself, atomically: on a cluster the submitting process may be gone by then.
#include <fmt/core.h>

#include "command.h"
#include "common/cli_checks.h"
#include "common/job_plan.h"
#include "core/error.h"
#include "core/json_file.h"

namespace aida::cli {

CommandRunner RegisterPaperTask(CLI::App& app) {
  auto jobs = std::make_shared<std::string>();
  auto index = std::make_shared<int>(0);
  CLI::App* cmd = app.add_subcommand("paper-task", "run one job of a Slurm array's jobs file (used by --executor slurm)");
  cmd->group("");  // internal: not listed in --help
  cmd->add_option("--jobs", *jobs, "jobs file (<out>/slurm/<stage>.jobs.json)")->required();
  cmd->add_option("--index", *index, "the job's index ($SLURM_ARRAY_TASK_ID)")->required()->check(aida::cli_checks::IntegerIn(0));
  return [jobs, index] {
    const PlannedJob p = JobFromJson(ReadJsonFile(*jobs), static_cast<std::size_t>(*index), *jobs);
    fmt::print("aida paper-task: {} ({} command(s)); log {}\n", p.job.name, p.job.commands.size(), p.job.log.string());
    std::fflush(stdout);
    const JobOutcome o = RunJobs({p.job}, 1, p.job.name, /*progress=*/false).front();
    if (!o.ok) {
      fmt::print(stderr, "aida paper-task: {}: command {} exited with {}; log: {}\n", p.job.name, o.failed_command + 1, o.exit_status,
                 p.job.log.string());
      return o.exit_status > 0 ? o.exit_status : kExitInputError;
    }
    fmt::print("aida paper-task: done in {:.1f} s -> {}\n", o.wall_s, p.marker.string());
    return kExitOk;
  };
}

}  // namespace aida::cli
