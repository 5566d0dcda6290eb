// Slurm as an executor of planned jobs (job_plan.h): every job not yet done becomes one task of a job
// array (sbatch --array), whose task runs `aida paper-task --jobs FILE --index $SLURM_ARRAY_TASK_ID` and
// writes the job's done.json itself. Arrays chain with --dependency=afterok. Jobs are followed by name with
// squeue (no accounting database needed) and by their markers, which stay the ground truth: a task is done
// when its marker records its signature, whatever squeue still knows about it.
// Assumes what a cluster's users assume: `--out`, the data and the aida program are on a file system every
// node sees at the same paths.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "common/job_plan.h"

namespace CLI {
class App;
}

namespace aida::cli {

struct SlurmOptions {
  std::string partition;  // --partition (empty: the cluster's default)
  std::string time;       // --time per task (empty: the partition's default)
  int cpus = 1;           // --cpus-per-task
  std::string extra;      // further sbatch arguments, split at white space
};

// Where a command's planned jobs run: `--executor local|slurm` and the Slurm options, shared by `aida paper`
// and `aida sweep`.
struct ExecutorArgs {
  std::string executor = "local";
  SlurmOptions slurm;
  bool no_wait = false;
};
void AddExecutorOptions(CLI::App& cmd, ExecutorArgs& args);
// Before any work: with slurm, sbatch and squeue must be on PATH; --no-wait only with slurm. InputError.
void CheckExecutor(const ExecutorArgs& args);

// The job name of a command's Slurm submissions into `out`: "<prefix>-<8 hex digits of out's path>".
std::string SlurmJobName(const std::string& prefix, const std::filesystem::path& out);

// Refuses (InputError naming --out) while a Slurm submission into `out` still has a job pending or running,
// other than the one this process runs in ($SLURM_JOB_ID, the aggregation): a second run into the same
// --out would clear that submission's outputs, and its removal of stale temporary files cannot tell a dead
// writer from a live one on another node. Nothing to check where nothing was submitted (no <out>/slurm).
void RefuseWhileSubmissionActive(const std::string& prefix, const std::filesystem::path& out);

// The whole Slurm path of a command whose work is `stages` of planned jobs (each stage's array starts after
// the previous one's) followed by `aggregate_argv` (the same command with the local executor, which finds
// every job done and writes the results): submits the jobs not yet done under the job name
// SlurmJobName(prefix, out), prints what it submitted, and follows it to the end unless `no_wait`, then
// prints the aggregation's output (the caller has checked RefuseWhileSubmissionActive). Returns false,
// submitting nothing, when every job is already done: the caller aggregates itself.
bool RunStagesOnSlurm(const std::string& prefix, const std::filesystem::path& out, const std::string& aida,
                      const std::vector<std::pair<std::string, const std::vector<PlannedJob>*>>& stages,
                      const std::vector<std::string>& aggregate_argv, const SlurmOptions& options, bool no_wait, bool progress);

}  // namespace aida::cli
