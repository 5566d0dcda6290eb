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
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_file.h"
#include "common/job_plan.h"
#include "common/slurm.h"
#include "model_io/discretisation.h"
#include "model_io/model_file.h"
#include "paper_figures.h"
#include "paper_report.h"
#include "paper_results.h"
#include "paper_variants.h"
#include "preprocess/dataset.h"
#include "training/aida_trainer.h"
#include "common/cli_checks.h"
#include "core/code_version.h"

namespace aida::cli {
namespace {

namespace fs = std::filesystem;
using paper::Metric;

struct PaperArgs {
  std::string data, out, discretisation, sumo_study;
  int seeds = 15, jobs = 0, episodes = 100, samples = 30, epochs = -1, extra_seeds = 3;
  double validation_fraction = 0;
  std::vector<std::string> models = paper::kProtocolModels;
  bool quick = false, quiet = false, ablation = false, lambda_sweep = false;
  ExecutorArgs run;
  std::string command_line;
};

// The settings a --quick run changes: a CI-sized run through every stage.
void ApplyQuick(PaperArgs& a, const CLI::App& cmd) {
  if (!a.quick) return;
  if (cmd.count("--seeds") == 0) a.seeds = 3;
  if (cmd.count("--episodes") == 0) a.episodes = 20;
  if (cmd.count("--samples") == 0) a.samples = 10;
  if (cmd.count("--epochs") == 0) a.epochs = 15;
  if (cmd.count("--extra-seeds") == 0) a.extra_seeds = 2;
}

// What runs: every model of --models over all seeds, the --ablation and --lambda-sweep variants over the
// first --extra-seeds seeds (with the protocol's AIDA as their reference row), in report order.
struct RunPlan {
  std::vector<paper::ModelVariant> variants;
  std::map<std::string, int> seeds;  // by variant name
  std::vector<std::string> protocol, ablation;
  std::vector<std::pair<double, std::string>> lambda_models;  // lambda -> run name (the default is the protocol's AIDA)
  bool needs_k15 = false;
};

RunPlan PlanRuns(const PaperArgs& a) {
  RunPlan plan;
  const int extra = std::min(a.extra_seeds, a.seeds);
  const auto add = [&](const std::string& name, int seeds) {
    if (plan.seeds.count(name)) {
      plan.seeds[name] = std::max(plan.seeds[name], seeds);
      return;
    }
    plan.variants.push_back(paper::VariantByName(name));
    plan.needs_k15 |= plan.variants.back().k15;
    plan.seeds[name] = seeds;
  };
  for (const std::string& m : a.models) {
    add(m, a.seeds);
    plan.protocol.push_back(m);
  }
  if (a.ablation || a.lambda_sweep) add(paper::kAida, extra);
  if (a.ablation) {
    for (const std::string& m : paper::AblationVariants()) {
      add(m, extra);
      plan.ablation.push_back(m);
    }
  }
  if (a.lambda_sweep) {
    for (const std::string& m : paper::LambdaSweepVariants()) {
      const double lambda = std::stod(paper::VariantByName(m).train_args.at(1));
      const std::string run = lambda == training::kDefaultLambda ? paper::kAida : m;
      add(run, extra);
      plan.lambda_models.emplace_back(lambda, run);
    }
  }
  return plan;
}

// The report's "Protocol vs the paper" table, from the run's actual configuration: the dataset's metadata, the
// discretisation and the model files of seed 0 (every seed of a model shares its configuration).
std::vector<paper::ProtocolRow> ProtocolRows(const PaperArgs& a, const paper::PaperResults& r, const preprocess::Dataset& dataset,
                                             const model_io::Discretisation& disc) {
  std::vector<paper::ProtocolRow> rows;
  const int K = static_cast<int>(disc.mixture.num_components());
  const auto has = [&](const std::string& m) { return std::find(r.models().begin(), r.models().end(), m) != r.models().end(); };
  rows.push_back({"data", "embedded SUMO recording in the INTERACTION layout (or the user's --data)", "INTERACTION DR_CHN_Merging_ZS",
                  "the INTERACTION data may not be redistributed; the embedded scenario resembles the segment"});
  const std::string bic = disc.bic_curve.is_null() ? "given (--discretisation)" : fmt::format("K = {} by BIC over K = 5..25", K);
  rows.push_back({"actions A = K", bic, "K = 15 by BIC", K == 15 ? "" : "BIC on our data; `--ablation` also runs K = 15"});
  // What the discrete actions can express: a model can brake no harder than its lowest component mean.
  const nlohmann::json accel = dataset.metadata.contains("summary") ? dataset.metadata["summary"]["feature_ranges"].value("accel_mps2", nlohmann::json())
                                                                    : nlohmann::json();
  rows.push_back({"action means", fmt::format("{:.2f} … {:.2f} m/s²{}", disc.mixture.means.minCoeff(), disc.mixture.means.maxCoeff(),
                                              accel.is_null() ? "" : fmt::format(" (recorded accelerations {:.2f} … {:.2f})", accel.value("min", 0.0), accel.value("max", 0.0))),
                  "not reported", "a discrete-action model brakes at most as hard as its lowest component mean"});
  if (disc.label_rule == models::ActionLabelRule::kNearestMean) {
    rows.push_back({"action labels", "the component with the nearest mean", "not stated",
                    "the most probable component of unequal-width components is not monotone: on the default data it labelled every "
                    "step above +1 m/s² with a braking component (models/action_gmm.h)"});
  } else {
    rows.push_back({"action labels", "the most probable component", "not stated",
                    "given (--discretisation): the most probable component can have the other sign than the acceleration"});
  }
  std::string ours_counts, paper_counts, at_k15;
  bool counts_equal = true;
  for (const std::string& m : r.models()) {
    const paper::SeedRun& run = r.Run(m, r.SeedsOf(m).front());
    const paper::ModelVariant v = paper::VariantByName(m);
    const long k15 = model_io::ExpectedParameterCount(v.model_type, run.hyperparameters, 15, run.model_file.string());
    ours_counts += fmt::format("{}{} {}", ours_counts.empty() ? "" : ", ", paper::DisplayName(m), run.num_parameters);
    at_k15 += fmt::format("{}{} {}", at_k15.empty() ? "" : ", ", paper::DisplayName(m), k15);
    paper_counts += fmt::format("{}{} {}", paper_counts.empty() ? "" : ", ", paper::DisplayName(m), v.paper_parameters);
    counts_equal &= run.num_parameters == v.paper_parameters;
  }
  rows.push_back({"parameters", ours_counts + fmt::format(" (at K = 15: {})", at_k15), paper_counts,
                  counts_equal ? "" : "the output layers scale with K; at K = 15 the remaining gaps are not itemised in the paper's appendix"});
  if (has(paper::kAida)) {
    const paper::SeedRun& run = r.Run(paper::kAida, r.SeedsOf(paper::kAida).front());
    const nlohmann::json& hp = run.hyperparameters;
    const nlohmann::json& tr = run.training;
    const int flow = hp.value("flow_hidden", 0);
    rows.push_back({"AIDA structure",
                    fmt::format("S = {}, A = {}, H = {}, {} covariance, {}", hp.value("num_states", 0), K, hp.value("horizon", 0),
                                hp.value("covariance", std::string()), flow > 0 ? fmt::format("shared MADE flow 2 x {}", flow) : "no flow"),
                    "S = 20, A = 15, H = 30, full covariance, IAF (MADE 2 x 30, ReLU)",
                    "the flow is oriented so a density takes one network pass (DESIGN.md sec. 4); same family"});
    rows.push_back({"AIDA learning rates", fmt::format("{} (flow {})", tr.value("learning_rate", 0.0), tr.value("flow_learning_rate", 0.0)),
                    "0.01 (flow 0.001)", ""});
    const int prediction_steps = hp.value("prediction_steps", 0);
    rows.push_back({"observation weight λ", fmt::format("{} (rule: the authors' code's one-step weight, fixed before seeing any data)",
                                                        hp.value("lambda", 0.0)),
                    "\"some λ > 0\"; the authors' code: 0.2, plus a 5-step prediction term 0.2, variance penalty 0.1, weight decay 3e-5",
                    "the paper leaves λ open (`--lambda-sweep` shows the trade-off)"});
    rows.push_back({"k-step prediction term",
                    prediction_steps > 0 ? fmt::format("{} steps, weight {}", prediction_steps, hp.value("prediction_weight", 0.0)) : "off",
                    "not in the paper's objective; the authors' code: 5 steps, weight 0.2",
                    prediction_steps > 0 ? "" : "the paper's objective; the code's term is the variant aida-pred5 (`--ablation`)"});
    rows.push_back({"EFE reward", "r(s,a) = −EFE (risk + ambiguity)", "appendix: r = EFE", "a sign slip in the appendix; an agent must move toward preferred states"});
  }
  std::string epochs;
  for (const std::string& m : r.models()) {
    if (paper::VariantByName(m).model_type == "idm") continue;
    const nlohmann::json& tr = r.Run(m, r.SeedsOf(m).front()).training;
    epochs += fmt::format("{}{} {} at lr {}", epochs.empty() ? "" : ", ", paper::DisplayName(m), tr.value("epochs", 0), tr.value("learning_rate", 0.0));
  }
  rows.push_back({"epochs, learning rate", epochs, "500 (BC 0.001, AIDA 0.01)", a.epochs > 0 && a.epochs != 500 ? "--epochs / --quick" : ""});
  if (has("idm")) {
    rows.push_back({"IDM fit", "Gaussian maximum likelihood by Ceres Levenberg-Marquardt to convergence", "maximum likelihood, 300 epochs of Adam at 0.005",
                    "the same optimum solved exactly; no epoch count to choose"});
    rows.push_back({"IDM residual", "recorded acceleration minus the realised IDM acceleration max(a_IDM, -v / 0.1 s)", "a_t - a_IDM (not stated)",
                    "a car at rest does not reverse; scoring the rule's brake against its recorded 0 biased a one-IDM recovery (d0 16 % low, "
                    "tau 9 % high)"});
  }
  if (has("idm-trajectory")) {
    rows.push_back({"IDM closed-loop calibration", "also run: spacing least squares behind the recorded leads (idm-trajectory)", "not in the paper",
                    "the field's standard calibration (Punzo et al. 2021); the one-step fit is biased by tracking noise in its regressors "
                    "(gap, speed) and cannot identify v0 from slow traffic"});
  }
  for (const std::string& m : r.models()) {
    if (paper::VariantByName(m).model_type == "idm") continue;  // the first gradient-trained model's record (they share these options)
    const nlohmann::json& tr = r.Run(m, r.SeedsOf(m).front()).training;
    rows.push_back({"batch, clipping, weight decay",
                    fmt::format("{} episodes, gradient-norm clip {}, weight decay {}", tr.value("batch_episodes", 0), tr.value("clip_norm", 0.0),
                                tr.value("weight_decay", 0.0)),
                    "100 episodes; clipping and decay not stated", "the paper does not state clipping"});
    break;
  }
  const nlohmann::json& meta = dataset.metadata;
  const nlohmann::json split = meta.contains("summary") ? meta["summary"].value("split", nlohmann::json()) : nlohmann::json();
  const double fraction = meta.contains("options") ? meta["options"].value("train_fraction", 0.7) : 0.7;
  rows.push_back({"train/test split",
                  split.is_null() ? fmt::format("{:.0f}/{:.0f} (dataset made before the vehicle split: by episode)", 100 * fraction, 100 * (1 - fraction))
                                  : fmt::format("{:.0f}/{:.0f} by vehicle (recording, track id), seed {}; achieved train share {:.3f} of episodes, {:.3f} of steps ({} / {} vehicles)",
                                                100 * fraction, 100 * (1 - fraction), meta["options"].value("seed", 0),
                                                split.value("train_share_episodes", 0.0), split.value("train_share_steps", 0.0),
                                                split["train"].value("vehicles", 0), split["test"].value("vehicles", 0)),
                  "70/30 of the dense lanes' trajectories", split.is_null() ? "rerun `aida preprocess` for the vehicle split" : ""});
  rows.push_back({"hold-out", a.validation_fraction > 0 ? fmt::format("{:.0f} % of the training episodes, by vehicle, the same for every model", 100 * a.validation_fraction)
                                                          : "none: every model trains on the whole training split",
                  "none", a.validation_fraction > 0 ? "--validation-fraction" : ""});
  rows.push_back({"episode lengths", "train >= 5 s, dense test >= 10 s, sparse test >= 5 s", "the same", ""});
  rows.push_back({"seeds", std::to_string(r.seeds().size()), "15", r.seeds().size() == 15 ? "" : "--seeds"});
  rows.push_back({"offline evaluation", fmt::format("{} sampled actions per step, MAE per episode, IQM", a.samples), "30 samples, IQM",
                  a.samples == 30 ? "" : "--samples / --quick"});
  rows.push_back({"online evaluation", fmt::format("{} random test episodes per group and seed; collisions do not end an episode", a.episodes),
                  "100 episodes; the simulator runs through overlaps", a.episodes == 100 ? "" : "--episodes / --quick"});
  rows.push_back({"reference-code extras", "none (no soft action targets, horizon mixture, prediction loss or variance penalty)",
                  "not in the paper", ""});
  return rows;
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return buffer;
}

// The command line of this run with the local executor: what the Slurm aggregation job runs (it finds
// every job done and writes the statistics, figures and report).
std::vector<std::string> LocalArgv(const PaperArgs& a, const std::string& aida, int jobs) {
  std::vector<std::string> argv = {aida, "paper", "--data", fs::absolute(a.data).string(), "--out", fs::absolute(a.out).string(),
                                   "--seeds", std::to_string(a.seeds), "--extra-seeds", std::to_string(a.extra_seeds),
                                   "--episodes", std::to_string(a.episodes), "--samples", std::to_string(a.samples),
                                   "--jobs", std::to_string(jobs), "--executor", "local", "-q"};
  std::string models;
  for (const std::string& m : a.models) models += (models.empty() ? "" : ",") + m;
  argv.insert(argv.end(), {"--models", models});
  if (a.epochs > 0) argv.insert(argv.end(), {"--epochs", std::to_string(a.epochs)});
  if (a.validation_fraction > 0) argv.insert(argv.end(), {"--validation-fraction", fmt::format("{}", a.validation_fraction)});
  if (!a.discretisation.empty()) argv.insert(argv.end(), {"--discretisation", fs::absolute(a.discretisation).string()});
  if (!a.sumo_study.empty()) argv.insert(argv.end(), {"--sumo-study", fs::absolute(a.sumo_study).string()});
  for (const auto& [flag, on] : {std::pair{"--quick", a.quick}, {"--ablation", a.ablation}, {"--lambda-sweep", a.lambda_sweep}}) {
    if (on) argv.push_back(flag);
  }
  return argv;
}

int RunPaper(const PaperArgs& a) {
  RequireWritableDirectory(a.out, "--out");
  CheckExecutor(a.run);
  RefuseWhileSubmissionActive("aida-paper", a.out);
  const auto start = std::chrono::steady_clock::now();
  if (a.seeds < 1) throw InputError({"--seeds", 0, ""}, "needs at least one seed");
  if (a.extra_seeds < 1) throw InputError({"--extra-seeds", 0, ""}, "needs at least one seed");
  const RunPlan plan = PlanRuns(a);
  // The SUMO study's table is read up front: a missing one is refused before any work.
  const std::string sumo_study = a.sumo_study.empty() ? "" : ReadWholeFile(fs::path(a.sumo_study) / "study.md");
  const preprocess::Dataset dataset = preprocess::ReadDataset(a.data);
  const int parallel = a.jobs > 0 ? a.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const fs::path out = fs::absolute(a.out), runs = out / "runs";
  const std::string aida = fs::read_symlink("/proc/self/exe").string();
  const std::string data = fs::absolute(a.data).string();
  int total_runs = 0;
  for (const auto& [name, seeds] : plan.seeds) total_runs += seeds;
  fmt::print("aida paper: {} model(s) x {} seed(s){}, {} runs, {} parallel job(s){}; data {} ({} episodes)\n", plan.protocol.size(), a.seeds,
             plan.variants.size() > plan.protocol.size() ? fmt::format(" + {} variant(s) x {} seed(s)", plan.variants.size() - plan.protocol.size(),
                                                                       std::min(a.extra_seeds, a.seeds))
                                                         : "",
             total_runs, parallel, a.quick ? ", quick" : "", a.data, dataset.episodes.size());
  // A run killed by SIGKILL leaves its writers' temporary files (no handler runs); the finished files
  // beside them are whole (written atomically) and the unfinished jobs have no done.json, so they rerun.
  const std::vector<fs::path> stale = RemoveStaleTemporaryFiles(out);
  if (!stale.empty()) fmt::print("  removed {} temporary file(s) of an interrupted run, e.g. {}\n", stale.size(), stale.front().string());
  std::fflush(stdout);  // before the children's progress on stderr
  Execution execution;

  // 1. The action discretisation, shared by every model and seed (K by BIC), and K = 15 for its ablation.
  std::string discretisation = a.discretisation.empty() ? "" : fs::absolute(a.discretisation).string();
  const std::string discretisation_k15 = (out / "discretisation-k15" / "discretisation.json").string();
  std::vector<PlannedJob> fits;
  if (discretisation.empty()) {
    discretisation = (out / "discretisation" / "discretisation.json").string();
    fits.push_back(Plan("discretisation", {{aida, "discretise", "--data", data, "--out", discretisation, "--seed", "0"}},
                        out / "discretisation", dataset.content_hash, aida::CodeVersion()));
  }
  if (plan.needs_k15) {
    fits.push_back(Plan("discretisation K=15", {{aida, "discretise", "--data", data, "--out", discretisation_k15, "--seed", "0", "--k", "15"}},
                        out / "discretisation-k15", dataset.content_hash, aida::CodeVersion()));
  }

  // 2. Every model and seed: train, evaluate offline (traced episodes shared by all seeds), evaluate online.
  std::vector<PlannedJob> jobs;
  std::map<std::pair<std::string, int>, fs::path> model_files;
  // Longest jobs first, so the last ones to finish are short.
  const std::vector<std::string> by_cost = {"bc-rnn", "aida", "bc-mlp", "idm"};
  std::vector<const paper::ModelVariant*> ordered;
  for (const std::string& type : by_cost) {
    for (const paper::ModelVariant& v : plan.variants) {
      if (v.model_type == type) ordered.push_back(&v);
    }
  }
  for (int seed = 0; seed < a.seeds; ++seed) {
    for (const paper::ModelVariant* v : ordered) {
      if (seed >= plan.seeds.at(v->name)) continue;
      const fs::path dir = runs / v->name / fmt::format("seed{}", seed);
      const fs::path file = dir / fmt::format("{}-seed{}.json", v->name, seed);
      model_files[{v->name, seed}] = file;
      std::vector<std::string> train_args = v->train_args;
      if (a.epochs > 0 && v->model_type != "idm") train_args.insert(train_args.end(), {"--epochs", std::to_string(a.epochs)});
      // The same held-out episodes for every model: the hold-out's seed is fixed, not the run's.
      if (a.validation_fraction > 0) {
        train_args.insert(train_args.end(), {"--validation-fraction", fmt::format("{}", a.validation_fraction), "--validation-seed", "0"});
      }
      const auto commands = paper::SeedRunCommands({aida, v->model_type, data, v->k15 ? discretisation_k15 : discretisation, seed, file.string(),
                                                    dir.string(), train_args, a.samples, a.episodes});
      jobs.push_back(Plan(fmt::format("{} seed {}", v->name, seed), commands, dir, dataset.content_hash, aida::CodeVersion()));
    }
  }
  // With Slurm: the discretisation's array, every model and seed's array after it, the aggregation after both.
  if (a.run.executor == "slurm" && RunStagesOnSlurm("aida-paper", out, aida, {{"discretisation", &fits}, {"models", &jobs}},
                                                LocalArgv(a, aida, a.run.slurm.cpus), a.run.slurm, a.run.no_wait, !a.quiet)) {
    return kExitOk;
  }
  ExecuteLocally(fits, parallel, "discretisation", !a.quiet, execution);
  const model_io::Discretisation disc = model_io::DiscretisationFromJson(ReadJsonFile(discretisation), discretisation);
  ExecuteLocally(jobs, parallel, "paper: train + evaluate", !a.quiet, execution);

  std::vector<paper::SeedRun> loaded, protocol_runs;
  std::vector<std::string> order;
  for (const paper::ModelVariant& v : plan.variants) order.push_back(v.name);
  for (const auto& [key, file] : model_files) {
    loaded.push_back(paper::LoadSeedRun(file.parent_path(), file, key.first, key.second,
                                        execution.wall_s[fmt::format("{} seed {}", key.first, key.second)]));
    if (std::find(plan.protocol.begin(), plan.protocol.end(), key.first) != plan.protocol.end()) protocol_runs.push_back(loaded.back());
  }
  const paper::PaperResults all(std::move(loaded), order);
  const paper::PaperResults results(std::move(protocol_runs), plan.protocol);

  // 3. AIDA's interpretability exports: the best seed by MAE IQM in the first (training) group, and the seed
  //    of the closed-loop episode shown (for its state ordering).
  paper::FigureInputs inputs;
  inputs.all = &all;
  inputs.lambda_models = plan.lambda_models;
  if (std::find(plan.protocol.begin(), plan.protocol.end(), paper::kAida) != plan.protocol.end()) {
    inputs.aida_seed = results.BestSeed(paper::kAida, results.groups().front(), Metric::kMaeIqm);
    inputs.online_episode = paper::FindCollisionTrace(results, inputs.aida_seed);
    std::vector<PlannedJob> inspect;
    std::set<int> inspected = {inputs.aida_seed};
    if (inputs.online_episode.seed >= 0) inspected.insert(inputs.online_episode.seed);
    for (int seed : inspected) {
      const fs::path dir = runs / paper::kAida / fmt::format("seed{}", seed) / "inspect";
      inspect.push_back(Plan(fmt::format("inspect aida seed {}", seed),
                             {{aida, "inspect", "--model", model_files[{paper::kAida, seed}].string(), "--data", data, "--out", dir.string()}},
                             dir, dataset.content_hash, aida::CodeVersion()));
    }
    ExecuteLocally(inspect, parallel, "inspect", false, execution);
    inputs.aida_inspect_dir = runs / paper::kAida / fmt::format("seed{}", inputs.aida_seed) / "inspect";
    inputs.online_inspect_dir = runs / paper::kAida / fmt::format("seed{}", inputs.online_episode.seed) / "inspect";
  }

  // 4. Summary files, figures and the report.
  paper::ReportContext context;
  context.command_line = a.command_line;
  context.code_version = aida::CodeVersion();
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
  context.ablation_models = plan.ablation;
  for (const auto& [lambda, run] : plan.lambda_models) context.lambda_models.push_back(run);
  context.protocol = ProtocolRows(a, results, dataset, disc);
  context.sumo_study_markdown = sumo_study;
  context.sumo_study_path = a.sumo_study.empty() ? "" : (fs::path(a.sumo_study) / "study.md").string();
  context.total_jobs = execution.reused + execution.run;
  context.reused_jobs = execution.reused;
  context.compute_s = execution.compute_s;
  const std::vector<paper::Figure> figures = paper::MakeFigures(results, inputs, out / "figures", parallel);
  context.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  all.WriteFiles(out, {{"command", a.command_line}, {"code_version", context.code_version}, {"data", a.data},
                           {"data_hash", dataset.content_hash}, {"quick", a.quick}, {"discretisation", discretisation},
                           {"wall_s", context.wall_s}, {"compute_s", context.compute_s}, {"reused_jobs", context.reused_jobs},
                           {"aida_inspected_seed", inputs.aida_seed}});
  paper::WriteReport(out / "report.md", results, all, figures, context);

  // 5. The summary table.
  fmt::print("\n  {:<16} {:<8} {:>6} {:>22} {:>20} {:>16} {:>16}\n", "model", "group", "seeds", "MAE IQM m/s^2", "ADE IQM m", "collisions %",
             "contacts/h");
  for (const std::string& model : all.models()) {
    for (const std::string& group : all.groups()) {
      fmt::print("  {:<16} {:<8} {:>6} {:>22} {:>20} {:>16} {:>16}\n", paper::DisplayName(model), group, all.SeedsOf(model).size(),
                 paper::MeanSd(all.PerSeed(model, group, Metric::kMaeIqm), 3), paper::MeanSd(all.PerSeed(model, group, Metric::kAdeIqm), 2),
                 paper::MeanSd(all.PerSeed(model, group, Metric::kCollisionRate), 1),
                 paper::MeanSd(all.PerSeed(model, group, Metric::kContactsPerHour), 1));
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
  cmd->add_option("--models", a->models, "models to run (the paper's four; also idm-trajectory, aida-gauss, aida-s10, aida-s30, aida-h10, aida-k15, aida-diag, aida-pred5, aida-lambda<x>)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_flag("--ablation", a->ablation, "also the ablations of the paper's fixed choices: no flow, S = 10/30, H = 10, K = 15, diagonal");
  cmd->add_flag("--lambda-sweep", a->lambda_sweep, "also AIDA with lambda in {0.05, 0.1, 0.2, 0.5, 1} and the trade-off figure");
  cmd->add_option("--extra-seeds", a->extra_seeds, "seeds of the ablation and sweep variants (--quick: 2)")->capture_default_str();
  cmd->add_option("--validation-fraction", a->validation_fraction,
                  "hold out this share of the training episodes (by vehicle, the same for every model) for validation curves; paper: 0")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.9));
  cmd->add_option("--jobs,-j", a->jobs, "parallel jobs (default: the number of cores)");
  cmd->add_option("--episodes", a->episodes, "online test episodes per lane group and seed (--quick: 20)")->capture_default_str();
  cmd->add_option("--samples", a->samples, "offline sampled actions per step (--quick: 10)")->capture_default_str();
  cmd->add_option("--epochs", a->epochs, "training epochs of BC and AIDA (default: 500; --quick: 15)");
  cmd->add_option("--discretisation", a->discretisation, "use this discretisation instead of fitting one");
  cmd->add_option("--sumo-study", a->sumo_study, "an `aida-sumo study` folder whose table the report shows (its study.md)");
  AddExecutorOptions(*cmd, a->run);
  cmd->add_flag("--quick", a->quick, "a CI-sized run of every stage (numbers are not the paper's protocol)");
  cmd->add_flag("--quiet,-q", a->quiet, "no progress output");
  cmd->get_option("--seeds")->check(aida::cli_checks::IntegerIn(1, 1000));
  cmd->get_option("--extra-seeds")->check(aida::cli_checks::IntegerIn(1, 1000));
  cmd->get_option("--validation-fraction")->check(aida::cli_checks::FractionBelowOne());
  cmd->get_option("--jobs")->check(aida::cli_checks::IntegerIn(1, 256));
  cmd->get_option("--episodes")->check(aida::cli_checks::IntegerIn(1));
  cmd->get_option("--samples")->check(aida::cli_checks::IntegerIn(1));
  cmd->get_option("--epochs")->check(aida::cli_checks::IntegerIn(1));
  return [a, cmd] {
    ApplyQuick(*a, *cmd);
    a->command_line = "aida paper --data " + a->data + " --out " + a->out + " --seeds " + std::to_string(a->seeds) +
                      (a->quick ? " --quick" : "") + (a->ablation ? " --ablation" : "") + (a->lambda_sweep ? " --lambda-sweep" : "") +
                      (a->run.executor == "local" ? "" : " --executor " + a->run.executor);
    return RunPaper(*a);
  };
}

}  // namespace aida::cli
