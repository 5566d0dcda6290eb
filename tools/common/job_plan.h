// Jobs that know when they are already done: a job of the job pool together with its done.json marker and
// the signature the marker must record (the commands without the program path, the dataset's content hash
// and the code version). `aida paper` and `aida sweep` plan their work as such jobs and run them with the
// local pool or as Slurm job arrays (slurm.h); a rerun runs only the jobs whose marker is missing or stale.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/job_pool.h"

namespace aida::cli {

struct PlannedJob {
  Job job;
  std::filesystem::path marker;  // done.json, beside the job's log
  nlohmann::json signature;
};

// A job in `dir`: log dir/log.txt, marker dir/done.json, written (atomically) once every command exited 0.
PlannedJob Plan(std::string name, std::vector<std::vector<std::string>> commands, const std::filesystem::path& dir,
                const std::string& data_hash, const std::string& code_version);

// True when the job's marker records exactly its signature; its recorded wall time in *wall_s.
bool AlreadyDone(const PlannedJob& job, double* wall_s);

// Removes a job's marker and log before it runs again, creating its folder.
void ClearForRun(const PlannedJob& job);

struct Execution {
  int reused = 0, run = 0;
  double compute_s = 0;                  // reused jobs' recorded times plus this run's
  std::map<std::string, double> wall_s;  // by job name
};

// The jobs not yet done, in order; the done ones are counted into `e` as reused.
std::vector<const PlannedJob*> PendingJobs(const std::vector<PlannedJob>& planned, Execution& e);

// Runs the jobs that are not already done on this machine, `parallel` at a time; InputError (context
// `label`) listing each failed job with its command and log.
void ExecuteLocally(const std::vector<PlannedJob>& planned, int parallel, const std::string& label, bool progress, Execution& e);

// The jobs file of a Slurm array (one task per job): name, commands, log, marker and signature of each.
nlohmann::json JobsToJson(const std::vector<const PlannedJob*>& jobs);
// One job of a jobs file, whose marker the task writes itself on success. InputError naming the file.
PlannedJob JobFromJson(const nlohmann::json& jobs, std::size_t index, const std::string& file);

}  // namespace aida::cli
