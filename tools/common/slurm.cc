#include "common/slurm.h"

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "common/cli_checks.h"
#include "core/atomic_file.h"
#include "core/child_process.h"
#include "core/delimited_text.h"
#include "core/error.h"
#include "core/hash.h"
#include "core/interrupt.h"
#include "core/json_file.h"
#include "core/progress.h"

namespace aida::cli {

namespace fs = std::filesystem;

namespace {

struct Captured {
  int status = 0;
  std::string output;  // stdout and stderr
};

// Runs a Slurm client program to its end and returns what it printed.
Captured RunCapturing(const std::vector<std::string>& argv, const fs::path& scratch) {
  fs::create_directories(scratch);
  const fs::path capture = scratch / fmt::format(".{}.out.{}", fs::path(argv.front()).filename().string(), ::getpid());
  Captured c;
  c.status = WaitForExit(SpawnWithLog(argv, capture, /*append=*/false));
  c.output = ReadWholeFile(capture);
  fs::remove(capture);
  return c;
}

bool OnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (!dir.empty() && ::access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

// A word for sh, in single quotes.
std::string ShellQuoted(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// A batch script that execs one command.
void WriteScript(const fs::path& file, const std::vector<std::string>& argv, const std::string& tail) {
  std::string line = "exec";
  for (const std::string& word : argv) line += " " + ShellQuoted(word);
  WriteFileAtomically(file, [&](std::ostream& os) { os << "#!/bin/sh\n" << line << tail << "\n"; });
  fs::permissions(file, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec, fs::perm_options::replace);
}

std::string Dependency(const std::vector<std::string>& after) {
  std::string ids;
  for (const std::string& id : after) {
    if (!id.empty()) ids += (ids.empty() ? "" : ":") + id;
  }
  return ids.empty() ? "" : "--dependency=afterok:" + ids;
}

struct SlurmTaskState {
  std::string state, reason;
};

// True for the states in which a job may still run (pending, running, completing, configuring, suspended...).
bool IsActive(const std::string& state) {
  static const std::set<std::string> kActive = {"PENDING", "RUNNING", "COMPLETING", "CONFIGURING", "SUSPENDED", "REQUEUED", "RESIZING", "SIGNALING", "STAGE_OUT"};
  return kActive.count(state) > 0;
}

// The state of every task of the jobs named `name` that squeue still knows: "ID_INDEX" or "ID" -> state
// and reason, e.g. {"41_3", {"FAILED", "NonZeroExitCode"}}.
std::vector<std::pair<std::string, SlurmTaskState>> QueryTasks(const std::string& name, const fs::path& scratch) {
  // By name, with every state: a job id squeue has already forgotten is simply absent (by id it would fail).
  const Captured c = RunCapturing({"squeue", "-h", "-r", "-t", "all", "-n", name, "-o", "%i|%T|%r"}, scratch);
  if (c.status != 0) throw InputError({"squeue", 0, ""}, fmt::format("exited with {}: {}", c.status, Trim(c.output)));
  std::vector<std::pair<std::string, SlurmTaskState>> tasks;
  std::stringstream lines(c.output);
  for (std::string line; std::getline(lines, line);) {
    const std::vector<std::string_view> f = SplitFields(line, '|');
    if (f.size() == 3) tasks.push_back({std::string(f[0]), {std::string(f[1]), std::string(f[2])}});
  }
  return tasks;
}

// One submitted array (or single job, for the aggregation) and the jobs of its tasks, in index order.
struct SlurmArray {
  std::string job_id;  // the array's job id
  std::vector<const PlannedJob*> jobs;
  std::filesystem::path output_pattern;  // Slurm's own output, %A_%a
};

class SlurmSubmission {
 public:
  // Every job of this submission gets the job name `name` (squeue -n follows them); its files go to `dir`.
  SlurmSubmission(std::string name, std::filesystem::path dir, SlurmOptions options, std::string aida_program);

  // Submits `jobs` (cleared for their run) as one array that starts after every array in `after` ended well.
  // Returns the array (empty job id when `jobs` is empty: nothing to run).
  SlurmArray SubmitArray(const std::string& stage, const std::vector<const PlannedJob*>& jobs, const std::vector<std::string>& after);

  // Submits one command that runs after `after` ended well and is cancelled by Slurm if they did not
  // (--kill-on-invalid-dep=yes). Returns its job id; its output goes to *output.
  std::string SubmitFinal(const std::string& stage, const std::vector<std::string>& argv, const std::vector<std::string>& after,
                          std::filesystem::path* output);

  // Follows the arrays and then `final_job` until none is pending or running, showing done / running /
  // pending tasks with rate and ETA. Throws InputError listing every task that did not finish (its job id,
  // Slurm's state and reason, the job's log and Slurm's output), and when the final job failed (with its
  // output, `final_output`).
  void Follow(const std::vector<SlurmArray>& arrays, const std::string& final_job, const std::filesystem::path& final_output,
              bool progress) const;

  const std::string& name() const { return name_; }

 private:
  std::vector<std::string> CommonArguments(const std::string& stage) const;
  std::string Sbatch(const std::vector<std::string>& arguments) const;

  std::string name_;
  std::filesystem::path dir_;
  SlurmOptions options_;
  std::string aida_;
};

}  // namespace

void AddExecutorOptions(CLI::App& cmd, ExecutorArgs& a) {
  cmd.add_option("--executor", a.executor, "where the jobs run: local (child processes, --jobs at a time) or slurm (job arrays)")
      ->capture_default_str()
      ->check(CLI::IsMember({"local", "slurm"}));
  cmd.add_option("--slurm-partition", a.slurm.partition, "sbatch --partition (default: the cluster's)");
  cmd.add_option("--slurm-time", a.slurm.time, "sbatch --time per task, e.g. 00:30:00 (default: the partition's)");
  cmd.add_option("--slurm-cpus", a.slurm.cpus, "sbatch --cpus-per-task (a task is single-threaded; the aggregation uses them)")
      ->capture_default_str()
      ->check(aida::cli_checks::IntegerIn(1, 256));
  cmd.add_option("--slurm-extra", a.slurm.extra, "further sbatch arguments, e.g. \"--account=A --qos=Q\"");
  cmd.add_flag("--no-wait", a.no_wait, "with --executor slurm: submit and return; a later run in the same --out aggregates");
}

void CheckExecutor(const ExecutorArgs& a) {
  if (a.executor != "slurm") {
    if (a.no_wait) throw InputError({"--no-wait", 0, ""}, "only with --executor slurm (the local executor runs the jobs itself)");
    return;
  }
  for (const char* program : {"sbatch", "squeue"}) {
    if (!OnPath(program)) {
      throw InputError({"--executor", 0, "slurm"}, fmt::format("'{}' is not on PATH (install Slurm's client, e.g. Debian's slurm-client)", program));
    }
  }
}

SlurmSubmission::SlurmSubmission(std::string name, fs::path dir, SlurmOptions options, std::string aida_program)
    : name_(std::move(name)), dir_(std::move(dir)), options_(std::move(options)), aida_(std::move(aida_program)) {
  fs::create_directories(dir_ / "logs");
}

std::vector<std::string> SlurmSubmission::CommonArguments(const std::string& stage) const {
  std::vector<std::string> args = {"sbatch", "--parsable", "--job-name=" + name_, fmt::format("--cpus-per-task={}", options_.cpus),
                                   "--comment=aida " + stage};
  if (!options_.partition.empty()) args.push_back("--partition=" + options_.partition);
  if (!options_.time.empty()) args.push_back("--time=" + options_.time);
  std::stringstream extra(options_.extra);
  for (std::string word; extra >> word;) args.push_back(word);
  return args;
}

std::string SlurmSubmission::Sbatch(const std::vector<std::string>& arguments) const {
  const Captured c = RunCapturing(arguments, dir_);
  const std::string out(Trim(c.output));
  const std::string id = out.substr(0, out.find(';'));  // --parsable: "id" or "id;cluster"
  if (c.status != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw InputError({"sbatch", 0, ""}, fmt::format("submission failed (exit {}): {}", c.status, out));
  }
  return id;
}

SlurmArray SlurmSubmission::SubmitArray(const std::string& stage, const std::vector<const PlannedJob*>& jobs,
                                        const std::vector<std::string>& after) {
  SlurmArray array;
  array.jobs = jobs;
  if (jobs.empty()) return array;
  const fs::path jobs_file = dir_ / (stage + ".jobs.json"), script = dir_ / (stage + ".sh");
  WriteJsonFile(jobs_file, JobsToJson(jobs), 1);
  WriteScript(script, {aida_, "paper-task", "--jobs", jobs_file.string(), "--index"}, " \"$SLURM_ARRAY_TASK_ID\"");
  for (const PlannedJob* p : jobs) ClearForRun(*p);
  array.output_pattern = dir_ / "logs" / (stage + "-%A_%a.out");
  std::vector<std::string> args = CommonArguments(stage);
  args.push_back(fmt::format("--array=0-{}", jobs.size() - 1));
  args.push_back("--output=" + array.output_pattern.string());
  if (const std::string d = Dependency(after); !d.empty()) args.insert(args.end(), {d, "--kill-on-invalid-dep=yes"});
  args.push_back(script.string());
  array.job_id = Sbatch(args);
  return array;
}

std::string SlurmSubmission::SubmitFinal(const std::string& stage, const std::vector<std::string>& argv, const std::vector<std::string>& after,
                                         fs::path* output) {
  const fs::path script = dir_ / (stage + ".sh");
  WriteScript(script, argv, "");
  *output = dir_ / "logs" / (stage + ".out");
  fs::remove(*output);
  std::vector<std::string> args = CommonArguments(stage);
  args.push_back("--output=" + output->string());
  if (const std::string d = Dependency(after); !d.empty()) args.insert(args.end(), {d, "--kill-on-invalid-dep=yes"});
  args.push_back(script.string());
  return Sbatch(args);
}

void SlurmSubmission::Follow(const std::vector<SlurmArray>& arrays, const std::string& final_job, const fs::path& final_output,
                             bool progress) const {
  std::set<std::string> ours = {final_job};
  long total = 0;
  for (const SlurmArray& a : arrays) {
    ours.insert(a.job_id);
    total += static_cast<long>(a.jobs.size());
  }
  const auto job_of = [](const std::string& task) { return task.substr(0, task.find('_')); };
  Progress bar("slurm " + name_, total, "tasks", progress);
  std::map<std::string, SlurmTaskState> last;  // by task id
  int failed_queries = 0;
  for (;;) {
    std::vector<std::pair<std::string, SlurmTaskState>> tasks;
    try {
      tasks = QueryTasks(name_, dir_);
      failed_queries = 0;
    } catch (const InputError&) {
      // A busy controller can time out a query; only a controller gone for 10 s ends the following.
      if (++failed_queries >= 5) throw;
      std::this_thread::sleep_for(std::chrono::seconds(2));
      continue;
    }
    last.clear();
    int running = 0, pending = 0;
    for (const auto& [task, s] : tasks) {
      if (!ours.count(job_of(task))) continue;
      last[task] = s;
      if (!IsActive(s.state)) continue;
      ++(s.state == "PENDING" ? pending : running);
    }
    long done = 0;
    for (const SlurmArray& a : arrays) {
      for (const PlannedJob* p : a.jobs) {
        double wall_s = 0;
        done += AlreadyDone(*p, &wall_s) ? 1 : 0;
      }
    }
    bar.Update(done, fmt::format("{} running, {} pending", running, pending));
    if (running + pending == 0) break;
    for (int i = 0; i < 20; ++i) {
      if (InterruptRequested()) {
        throw InputError({"slurm", 0, ""}, fmt::format("stopped following; the jobs named '{}' go on running (squeue -n {}; rerun to follow)", name_, name_));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  bar.Finish();
  std::string failures, ended_after_done;
  for (const SlurmArray& a : arrays) {
    for (std::size_t i = 0; i < a.jobs.size(); ++i) {
      const std::string task = fmt::format("{}_{}", a.job_id, i);
      const auto it = last.find(task);
      double wall_s = 0;
      if (AlreadyDone(*a.jobs[i], &wall_s)) {
        // A task cancelled (or killed) between writing its done.json and exiting: its result is complete and
        // kept, but Slurm counts it as failed, so the aggregation's afterok dependency never holds.
        if (it != last.end() && it->second.state != "COMPLETED") {
          ended_after_done += fmt::format("\n  {}: Slurm job {} {} after its done.json was written (its result is kept)",
                                          a.jobs[i]->job.name, task, it->second.state);
        }
        continue;
      }
      std::string output = a.output_pattern.string();
      output.replace(output.find("%A_%a"), 5, task);
      failures += fmt::format("\n  {}: Slurm job {} {}; log: {}; Slurm output: {}", a.jobs[i]->job.name, task,
                              it == last.end() ? "ended without its done.json (no longer known to squeue)"
                                               : it->second.state + (it->second.reason == "None" ? "" : " (" + it->second.reason + ")"),
                              a.jobs[i]->job.log.string(), output);
    }
  }
  if (!failures.empty()) throw InputError({"slurm", 0, ""}, "tasks failed (finished ones are kept; rerun to resume):" + failures);
  const auto f = last.find(final_job);
  if (!final_job.empty() && (f == last.end() || f->second.state != "COMPLETED")) {
    throw InputError({"slurm", 0, ""}, fmt::format("the aggregation job {} {}; its output: {}", final_job,
                                                   f == last.end() ? "is no longer known to squeue" : "ended " + f->second.state + " (" + f->second.reason + ")",
                                                   final_output.string()) +
                                           (ended_after_done.empty() ? std::string() : "; rerun to aggregate:" + ended_after_done));
  }
}

std::string SlurmJobName(const std::string& prefix, const fs::path& out) {
  Fnv1a64 hash;
  hash.Update(fs::absolute(out).lexically_normal().string());
  return prefix + "-" + hash.hex().substr(0, 8);
}

void RefuseWhileSubmissionActive(const std::string& prefix, const fs::path& out) {
  if (!fs::is_directory(out / "slurm") || !OnPath("squeue")) return;
  const std::string name = SlurmJobName(prefix, out);
  const char* self = std::getenv("SLURM_JOB_ID");
  for (const auto& [task, state] : QueryTasks(name, out / "slurm")) {
    if (!IsActive(state.state) || (self != nullptr && task == self)) continue;
    throw InputError({"--out", 0, ""}, fmt::format("{}: a Slurm submission into it is still running (job {} {}); wait for it "
                                                   "(squeue -n {}) or cancel it (scancel -n {})",
                                                   out.string(), task, state.state, name, name));
  }
}

bool RunStagesOnSlurm(const std::string& prefix, const fs::path& out, const std::string& aida,
                      const std::vector<std::pair<std::string, const std::vector<PlannedJob>*>>& stages,
                      const std::vector<std::string>& aggregate_argv, const SlurmOptions& options, bool no_wait, bool progress) {
  Execution done;
  std::vector<std::vector<const PlannedJob*>> todo;
  std::size_t num_todo = 0;
  for (const auto& [stage, jobs] : stages) {
    todo.push_back(PendingJobs(*jobs, done));
    num_todo += todo.back().size();
  }
  if (num_todo == 0) {
    fmt::print("  every job is done ({} reused); aggregating here\n", done.reused);
    return false;
  }
  SlurmSubmission slurm(SlurmJobName(prefix, out), out / "slurm", options, aida);
  std::vector<SlurmArray> arrays;
  std::vector<std::string> ids;
  std::string submitted;
  fs::path aggregate_output;
  std::string aggregate;
  try {
    for (std::size_t i = 0; i < stages.size(); ++i) {
      arrays.push_back(slurm.SubmitArray(stages[i].first, todo[i], {ids.empty() ? "" : ids.back()}));
      if (!arrays.back().job_id.empty()) ids.push_back(arrays.back().job_id);
      submitted += fmt::format("{} {} task(s){}, ", todo[i].size(), stages[i].first,
                               arrays.back().job_id.empty() ? "" : " (array " + arrays.back().job_id + ")");
    }
    aggregate = slurm.SubmitFinal("aggregate", aggregate_argv, ids, &aggregate_output);
  } catch (const InputError&) {
    // A half-made submission would run without its aggregation and block reruns: cancel what was submitted.
    if (!ids.empty()) {
      std::vector<std::string> cancel = {"scancel"};
      cancel.insert(cancel.end(), ids.begin(), ids.end());
      RunCapturing(cancel, out / "slurm");
    }
    throw;
  }
  fmt::print("  submitted to Slurm as '{}': {}aggregation job {} ({} job(s) already done)\n", slurm.name(), submitted, aggregate, done.reused);
  if (no_wait) {
    fmt::print("  --no-wait: follow with `squeue -n {}`; the aggregation job writes the results into {}, and the same command\n"
               "  with the same --out aggregates whatever is done by then\n",
               slurm.name(), out.string());
    return true;
  }
  std::fflush(stdout);
  slurm.Follow(arrays, aggregate, aggregate_output, progress);
  fmt::print("{}", ReadWholeFile(aggregate_output));
  fmt::print("  Slurm output of the aggregation: {}\n", aggregate_output.string());
  return true;
}

}  // namespace aida::cli
