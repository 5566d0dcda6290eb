// `aida paper`: the paper's whole protocol (Sec. V-C, V-D) in one command. Fits the action discretisation
// once, then for every model and seed trains, evaluates offline and online (one child process per job,
// `--jobs` at a time), inspects AIDA's best seed, and writes the summary, figures and report:
//   <out>/report.md, summary.json, seeds.csv, welch.csv, idm_parameters.csv, figures/*.png (+ src/),
//   runs/<model>/seed<k>/{<model>-seed<k>.json, offline*.csv/json, online*.csv/json, log.txt, done.json}.
// Resumable: a job whose done.json records the same commands, dataset and code version is not run again.
#include <fmt/core.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>
#include <thread>

#include "command.h"
#include "core/error.h"
#include "core/json_file.h"
#include "job_pool.h"
#include "model_io/discretisation.h"
#include "paper_figures.h"
#include "paper_report.h"
#include "paper_results.h"
#include "preprocess/dataset.h"

namespace aida::cli {
namespace {

namespace fs = std::filesystem;
using paper::Metric;

struct PaperArgs {
  std::string data, out, discretisation;
  int seeds = 15, jobs = 0, episodes = 100, samples = 30, epochs = -1;
  std::vector<std::string> models = paper::kAllModels;
  bool quick = false, quiet = false;
  std::string command_line;
};

// The settings a --quick run changes: a CI-sized run through every stage.
void ApplyQuick(PaperArgs& a, const CLI::App& cmd) {
  if (!a.quick) return;
  if (cmd.count("--seeds") == 0) a.seeds = 3;
  if (cmd.count("--episodes") == 0) a.episodes = 20;
  if (cmd.count("--samples") == 0) a.samples = 10;
  if (cmd.count("--epochs") == 0) a.epochs = 15;
}

// A job together with what makes it reusable: its commands without the program path, and the dataset.
struct PlannedJob {
  Job job;
  fs::path marker;  // done.json
  nlohmann::json signature;
};

nlohmann::json SignatureOf(const Job& job, const std::string& data_hash) {
  nlohmann::json commands = nlohmann::json::array();
  for (const auto& argv : job.commands) commands.push_back(std::vector<std::string>(argv.begin() + 1, argv.end()));
  return {{"commands", commands}, {"data_hash", data_hash}, {"code_version", AIDA_CODE_VERSION}};
}

// True when `marker` records exactly `signature` (the job ran to the end with the same inputs).
bool AlreadyDone(const fs::path& marker, const nlohmann::json& signature, double* wall_s) {
  if (!fs::exists(marker)) return false;
  try {
    const nlohmann::json done = ReadJsonFile(marker);
    if (done.value("signature", nlohmann::json()) != signature) return false;
    *wall_s = done.value("wall_s", 0.0);
    return true;
  } catch (const InputError&) {
    return false;  // unreadable marker: run again
  }
}

PlannedJob Plan(std::string name, std::vector<std::vector<std::string>> commands, const fs::path& dir, const std::string& data_hash) {
  PlannedJob p;
  p.job.name = std::move(name);
  p.job.commands = std::move(commands);
  p.job.log = dir / "log.txt";
  p.marker = dir / "done.json";
  p.signature = SignatureOf(p.job, data_hash);
  p.job.on_success = [marker = p.marker, signature = p.signature](double wall_s) {
    WriteJsonFile(marker, {{"signature", signature}, {"wall_s", wall_s}}, 1);
  };
  return p;
}

struct Execution {
  int reused = 0, run = 0;
  double compute_s = 0;  // reused jobs' recorded times plus this run's
  std::map<std::string, double> wall_s;  // by job name
};

// Runs the jobs that are not already done; InputError listing the failed ones with their logs.
void Execute(const std::vector<PlannedJob>& planned, int parallel, const std::string& label, bool progress, Execution& e) {
  std::vector<Job> todo;
  for (const PlannedJob& p : planned) {
    double wall_s = 0;
    if (AlreadyDone(p.marker, p.signature, &wall_s)) {
      ++e.reused;
      e.compute_s += wall_s;
      e.wall_s[p.job.name] = wall_s;
      continue;
    }
    fs::remove(p.marker);
    fs::create_directories(p.job.log.parent_path());
    fs::remove(p.job.log);
    todo.push_back(p.job);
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

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return buffer;
}

int RunPaper(const PaperArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  for (const std::string& m : a.models) {
    if (std::find(paper::kAllModels.begin(), paper::kAllModels.end(), m) == paper::kAllModels.end()) {
      throw InputError({"--models", 0, m}, "unknown model (idm, bc-mlp, bc-rnn, aida)");
    }
  }
  if (a.seeds < 1) throw InputError({"--seeds", 0, ""}, "needs at least one seed");
  const preprocess::Dataset dataset = preprocess::ReadDataset(a.data);
  const int parallel = a.jobs > 0 ? a.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const fs::path out = fs::absolute(a.out), runs = out / "runs";
  const std::string aida = fs::read_symlink("/proc/self/exe").string();
  const std::string data = fs::absolute(a.data).string();
  fmt::print("aida paper: {} model(s) x {} seed(s), {} parallel job(s){}; data {} ({} episodes)\n", a.models.size(), a.seeds,
             parallel, a.quick ? ", quick" : "", a.data, dataset.episodes.size());
  std::fflush(stdout);  // before the children's progress on stderr
  Execution execution;

  // 1. The action discretisation, shared by every model and seed.
  std::string discretisation = a.discretisation.empty() ? "" : fs::absolute(a.discretisation).string();
  if (discretisation.empty()) {
    discretisation = (out / "discretisation" / "discretisation.json").string();
    Execute({Plan("discretisation", {{aida, "discretise", "--data", data, "--out", discretisation, "--seed", "0"}}, out / "discretisation",
                  dataset.content_hash)},
            1, "discretisation", !a.quiet, execution);
  }
  const model_io::Discretisation disc = model_io::DiscretisationFromJson(ReadJsonFile(discretisation), discretisation);

  // 2. Every model and seed: train, evaluate offline (traced episodes shared by all seeds), evaluate online.
  std::vector<PlannedJob> jobs;
  std::map<std::pair<std::string, int>, fs::path> model_files;
  // Longest jobs first, so the last ones to finish are short.
  const std::vector<std::string> by_cost = {"bc-rnn", "aida", "bc-mlp", "idm"};
  for (int seed = 0; seed < a.seeds; ++seed) {
    for (const std::string& model : by_cost) {
      if (std::find(a.models.begin(), a.models.end(), model) == a.models.end()) continue;
      const fs::path dir = runs / model / fmt::format("seed{}", seed);
      const fs::path file = dir / fmt::format("{}-seed{}.json", model, seed);
      model_files[{model, seed}] = file;
      std::vector<std::string> train = {aida, "train", "-q", "--model", model, "--data", data, "--discretisation", discretisation,
                                        "--seed", std::to_string(seed), "--out", file.string()};
      if (a.epochs > 0 && model != "idm") train.insert(train.end(), {"--epochs", std::to_string(a.epochs)});
      const std::vector<std::string> offline = {aida, "evaluate", "offline", "-q", "--data", data, "--model", file.string(), "--out",
                                                dir.string(), "--seed", std::to_string(seed), "--trace-seed", "0", "--samples",
                                                std::to_string(a.samples)};
      const std::vector<std::string> online = {aida, "evaluate", "online", "--data", data, "--model", file.string(), "--out", dir.string(),
                                               "--seed", std::to_string(seed), "--episodes", std::to_string(a.episodes)};
      jobs.push_back(Plan(fmt::format("{} seed {}", model, seed), {train, offline, online}, dir, dataset.content_hash));
    }
  }
  Execute(jobs, parallel, "paper: train + evaluate", !a.quiet, execution);

  std::vector<paper::SeedRun> loaded;
  for (const auto& [key, file] : model_files) {
    loaded.push_back(paper::LoadSeedRun(file.parent_path(), file, key.first, key.second,
                                        execution.wall_s[fmt::format("{} seed {}", key.first, key.second)]));
  }
  const paper::PaperResults results(std::move(loaded));

  // 3. AIDA's interpretability exports: the best seed by MAE IQM in the first (training) group, and the seed
  //    of the closed-loop episode shown (for its state ordering).
  paper::FigureInputs inputs;
  if (std::find(a.models.begin(), a.models.end(), paper::kAida) != a.models.end()) {
    inputs.aida_seed = results.BestSeed(paper::kAida, results.groups().front(), Metric::kMaeIqm);
    inputs.online_episode = paper::FindCollisionTrace(results, inputs.aida_seed);
    std::vector<PlannedJob> inspect;
    std::set<int> inspected = {inputs.aida_seed};
    if (inputs.online_episode.seed >= 0) inspected.insert(inputs.online_episode.seed);
    for (int seed : inspected) {
      const fs::path dir = runs / paper::kAida / fmt::format("seed{}", seed) / "inspect";
      inspect.push_back(Plan(fmt::format("inspect aida seed {}", seed),
                             {{aida, "inspect", "--model", model_files[{paper::kAida, seed}].string(), "--data", data, "--out", dir.string()}},
                             dir, dataset.content_hash));
    }
    Execute(inspect, parallel, "inspect", false, execution);
    inputs.aida_inspect_dir = runs / paper::kAida / fmt::format("seed{}", inputs.aida_seed) / "inspect";
    inputs.online_inspect_dir = runs / paper::kAida / fmt::format("seed{}", inputs.online_episode.seed) / "inspect";
  }

  // 4. Summary files, figures and the report.
  paper::ReportContext context;
  context.command_line = a.command_line;
  context.code_version = AIDA_CODE_VERSION;
  context.generated_utc = UtcNow();
  context.data_path = a.data;
  context.data_hash = dataset.content_hash;
  std::map<std::string, int> train_count, test_count;
  for (const auto& e : dataset.episodes) ++(e.split == preprocess::Split::kTest ? test_count : train_count)[e.group];
  context.train_episodes_by_group.assign(train_count.begin(), train_count.end());
  context.test_episodes_by_group.assign(test_count.begin(), test_count.end());
  context.num_actions = static_cast<int>(disc.mixture.num_components());
  context.quick = a.quick;
  context.samples_per_step = a.samples;
  context.online_episodes = a.episodes;
  context.epochs = a.epochs > 0 ? a.epochs : 500;
  context.total_jobs = execution.reused + execution.run;
  context.reused_jobs = execution.reused;
  context.compute_s = execution.compute_s;
  const std::vector<paper::Figure> figures = paper::MakeFigures(results, inputs, out / "figures", parallel);
  context.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  results.WriteFiles(out, {{"command", a.command_line}, {"code_version", context.code_version}, {"data", a.data},
                           {"data_hash", dataset.content_hash}, {"quick", a.quick}, {"discretisation", discretisation},
                           {"wall_s", context.wall_s}, {"compute_s", context.compute_s}, {"reused_jobs", context.reused_jobs},
                           {"aida_inspected_seed", inputs.aida_seed}});
  paper::WriteReport(out / "report.md", results, figures, context);

  // 5. The summary table.
  fmt::print("\n  {:<8} {:<8} {:>22} {:>20} {:>16}\n", "model", "group", "MAE IQM m/s^2", "ADE IQM m", "collisions %");
  for (const std::string& model : results.models()) {
    for (const std::string& group : results.groups()) {
      fmt::print("  {:<8} {:<8} {:>22} {:>20} {:>16}\n", paper::DisplayName(model), group,
                 paper::MeanSd(results.PerSeed(model, group, Metric::kMaeIqm), 3), paper::MeanSd(results.PerSeed(model, group, Metric::kAdeIqm), 2),
                 paper::MeanSd(results.PerSeed(model, group, Metric::kCollisionRate), 1));
    }
  }
  for (const paper::Comparison& c : results.Comparisons()) {
    if (c.metric == Metric::kCollisionRate) continue;
    fmt::print("  Welch {} {} vs AIDA: t = {:.2f}, df = {:.1f}, p = {:.3g}\n", paper::MetricKey(c.metric), paper::DisplayName(c.baseline) + " " + c.group,
               c.welch.t, c.welch.degrees_of_freedom, c.welch.p_two_sided);
  }
  fmt::print("  {} jobs ({} reused), {:.1f} min wall, {:.1f} min compute\n", context.total_jobs, context.reused_jobs, context.wall_s / 60,
             context.compute_s / 60);
  fmt::print("  -> {}/report.md (+ summary.json, seeds.csv, welch.csv, idm_parameters.csv, figures/)\n", out.string());
  return kExitOk;
}

}  // namespace

CommandRunner RegisterPaper(CLI::App& app) {
  auto a = std::make_shared<PaperArgs>();
  CLI::App* cmd = app.add_subcommand("paper", "the paper's protocol: train and evaluate every model over seeds, statistics, figures, report");
  cmd->add_option("--data", a->data, "car-following dataset (aida preprocess)")->required();
  cmd->add_option("--out,-o", a->out, "report directory (reruns resume in it)")->required();
  cmd->add_option("--seeds", a->seeds, "seeds 0..N-1 per model (paper: 15; --quick: 3)")->capture_default_str();
  cmd->add_option("--models", a->models, "models to run")->delimiter(',')->capture_default_str();
  cmd->add_option("--jobs,-j", a->jobs, "parallel jobs (default: the number of cores)");
  cmd->add_option("--episodes", a->episodes, "online test episodes per lane group and seed (--quick: 20)")->capture_default_str();
  cmd->add_option("--samples", a->samples, "offline sampled actions per step (--quick: 10)")->capture_default_str();
  cmd->add_option("--epochs", a->epochs, "training epochs of BC and AIDA (default: 500; --quick: 15)");
  cmd->add_option("--discretisation", a->discretisation, "use this discretisation instead of fitting one");
  cmd->add_flag("--quick", a->quick, "a CI-sized run of every stage (numbers are not the paper's protocol)");
  cmd->add_flag("--quiet,-q", a->quiet, "no progress output");
  return [a, cmd] {
    ApplyQuick(*a, *cmd);
    a->command_line = "aida paper --data " + a->data + " --out " + a->out + " --seeds " + std::to_string(a->seeds) +
                      (a->quick ? " --quick" : "");
    return RunPaper(*a);
  };
}

}  // namespace aida::cli
