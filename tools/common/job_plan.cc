#include "common/job_plan.h"

#include <fmt/core.h>

#include "core/error.h"
#include "core/json_file.h"

namespace aida::cli {

namespace fs = std::filesystem;

namespace {

nlohmann::json SignatureOf(const Job& job, const std::string& data_hash, const std::string& code_version) {
  nlohmann::json commands = nlohmann::json::array();
  for (const auto& argv : job.commands) commands.push_back(std::vector<std::string>(argv.begin() + 1, argv.end()));
  return {{"commands", commands}, {"data_hash", data_hash}, {"code_version", code_version}};
}

// The marker writer: the job ran to the end with these inputs.
void MarkDoneOnSuccess(PlannedJob& p) {
  p.job.on_success = [marker = p.marker, signature = p.signature](double wall_s) {
    WriteJsonFile(marker, {{"signature", signature}, {"wall_s", wall_s}}, 1);
  };
}

}  // namespace

PlannedJob Plan(std::string name, std::vector<std::vector<std::string>> commands, const fs::path& dir, const std::string& data_hash,
                const std::string& code_version) {
  PlannedJob p;
  p.job.name = std::move(name);
  p.job.commands = std::move(commands);
  p.job.log = dir / "log.txt";
  p.marker = dir / "done.json";
  p.signature = SignatureOf(p.job, data_hash, code_version);
  MarkDoneOnSuccess(p);
  return p;
}

bool AlreadyDone(const PlannedJob& job, double* wall_s) {
  if (!fs::exists(job.marker)) return false;
  try {
    const nlohmann::json done = ReadJsonFile(job.marker);
    if (done.value("signature", nlohmann::json()) != job.signature) return false;
    *wall_s = done.value("wall_s", 0.0);
    return true;
  } catch (const InputError&) {
    return false;  // unreadable marker: run again
  }
}

void ClearForRun(const PlannedJob& job) {
  fs::remove(job.marker);
  fs::create_directories(job.job.log.parent_path());
  fs::remove(job.job.log);
}

std::vector<const PlannedJob*> PendingJobs(const std::vector<PlannedJob>& planned, Execution& e) {
  std::vector<const PlannedJob*> pending;
  for (const PlannedJob& p : planned) {
    double wall_s = 0;
    if (AlreadyDone(p, &wall_s)) {
      ++e.reused;
      e.compute_s += wall_s;
      e.wall_s[p.job.name] = wall_s;
    } else {
      pending.push_back(&p);
    }
  }
  return pending;
}

void ExecuteLocally(const std::vector<PlannedJob>& planned, int parallel, const std::string& label, bool progress, Execution& e) {
  std::vector<Job> todo;
  for (const PlannedJob* p : PendingJobs(planned, e)) {
    ClearForRun(*p);
    todo.push_back(p->job);
  }
  if (todo.empty()) return;
  const std::vector<JobOutcome> outcomes = RunJobs(todo, parallel, label, progress);
  std::string failures;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    ++e.run;
    e.compute_s += outcomes[i].wall_s;
    e.wall_s[outcomes[i].name] = outcomes[i].wall_s;
    if (!outcomes[i].ok) {
      failures += fmt::format("\n  {}: command {} exited with {}; log: {}", outcomes[i].name, outcomes[i].failed_command + 1,
                              outcomes[i].exit_status, todo[i].log.string());
    }
  }
  if (!failures.empty()) {
    throw InputError({label, 0, ""}, "jobs failed (finished jobs are kept; rerun to resume):" + failures);
  }
}

nlohmann::json JobsToJson(const std::vector<const PlannedJob*>& jobs) {
  nlohmann::json out = nlohmann::json::array();
  for (const PlannedJob* p : jobs) {
    out.push_back({{"name", p->job.name},
                   {"commands", p->job.commands},
                   {"log", p->job.log.string()},
                   {"marker", p->marker.string()},
                   {"signature", p->signature}});
  }
  return {{"format", "aida-jobs"}, {"version", 1}, {"jobs", out}};
}

PlannedJob JobFromJson(const nlohmann::json& file_json, std::size_t index, const std::string& file) {
  if (file_json.value("format", "") != "aida-jobs" || file_json.value("version", 0) != 1 || !file_json.contains("jobs") ||
      !file_json["jobs"].is_array()) {
    throw InputError({file, 0, "format"}, "not an aida jobs file of version 1");
  }
  const nlohmann::json& jobs = file_json["jobs"];
  if (index >= jobs.size()) {
    throw InputError({file, 0, "jobs"}, fmt::format("has {} job(s); there is no job {}", jobs.size(), index));
  }
  try {
    const nlohmann::json& j = jobs[index];
    PlannedJob p;
    p.job.name = j.at("name").get<std::string>();
    p.job.commands = j.at("commands").get<std::vector<std::vector<std::string>>>();
    p.job.log = j.at("log").get<std::string>();
    p.marker = j.at("marker").get<std::string>();
    p.signature = j.at("signature");
    if (p.job.commands.empty() || p.job.commands.front().empty()) throw InputError({file, 0, "commands"}, "a job needs a command");
    MarkDoneOnSuccess(p);
    return p;
  } catch (const nlohmann::json::exception& e) {
    throw InputError({file, 0, fmt::format("jobs[{}]", index)}, e.what());
  }
}

}  // namespace aida::cli
