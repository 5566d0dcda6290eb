// `aida edit`: model editing of a trained AIDA for near-crash observations (paper Sec. VI; the edit itself
// is models/aida_edit.h, or with --method demonstration training/aida_demonstration_edit.h). Writes the edited model and, beside it (--report, default <out stem>_edit/):
//   edit.json         the options, the near-crash state (its mean observation in physical units, its
//                     escape probability per action), what changed and by how much (learned parameters:
//                     none; learned probabilities and per-state policies: the largest change), the policy
//                     over the near-crash grid before/after, the opening state (its response, its escape
//                     probability per action, the policy over its grid) and, with --data, how often the edited belief
//                     enters the near-crash state on the dataset and the action log-likelihood before/after
//   policy_grid.csv   per (gap, closing speed): expected acceleration of the policy before/after, b(s*) + b(s_c);
//                     near_crash is 1 inside the near-crash region, 2 inside the close-gap region; then the
//                     opening region's grid (a leader pulling away at the region's gaps and speeds) with near_crash 3
//   policy_grid.png   the same as two heat maps (gnuplot) with the near-crash region's boundary
#include <fmt/core.h>

#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include "command.h"
#include "core/atomic_file.h"
#include "core/child_process.h"
#include "core/error.h"
#include "core/json_file.h"
#include "features/car_following_features.h"
#include "model_io/agent_factory.h"
#include "model_io/model_file.h"
#include "models/aida_edit.h"
#include "models/aida_inspection.h"
#include "models/aida_objective.h"
#include "training/aida_demonstration_edit.h"
#include "training/aida_trainer.h"
#include "common/cli_checks.h"

namespace aida::cli {
namespace {

namespace fs = std::filesystem;

// An emergency stop on a dry road (0.7 g), within SUMO's passenger-car emergencyDecel of 9 m/s^2. It was
// SUMO's default passenger-car decel, 4.5 m/s^2, a firm brake SUMO's own drivers use: measured on the merging
// scenario (3 models x 3 seeds, 30 % share), 7 of 9 primary contacts of seed 1 were edited followers braking
// at -4.5 into edited leaders braking at -4.5; with 6, 7 or 8 m/s^2 the primary contacts of the seed-0
// model fell from 7.0 to 0.3, 0.0 and 0.0 per run (closing notes of issue 16).
constexpr double kDefaultEmergencyBrake_mps2 = 7.0;

struct EditArgs {
  EditArgs() { edit.emergency_brake_mps2 = kDefaultEmergencyBrake_mps2; }
  std::string model, out, report, data;
  std::string close_gap = "auto";  // auto | off | metres
  std::string method = "direct";   // direct | demonstration (training/aida_demonstration_edit.h)
  models::NearCrashEditOptions edit;
  training::DemonstrationEditOptions demonstration;
  int grid = 40;
};

// The close gap `--close-gap auto` takes: this quantile of the training split's gaps (closer than all but
// 0.1 % of the demonstrated steps; a quantile, not the minimum, so one tracking glitch does not set it).
constexpr double kCloseGapQuantile = 1e-3;

double TrainingGapQuantile(const preprocess::Dataset& dataset, double q, const std::string& path) {
  std::vector<double> gaps;
  for (const auto& e : dataset.episodes) {
    if (e.split != preprocess::Split::kTrain) continue;
    for (Eigen::Index t = 0; t < e.steps.rows(); ++t) gaps.push_back(e.steps(t, preprocess::kGap));
  }
  if (gaps.empty()) throw InputError({path, 0, "episodes"}, "the dataset has no training steps to take the close gap from");
  const std::size_t k = static_cast<std::size_t>(q * static_cast<double>(gaps.size() - 1));
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(k), gaps.end());
  return gaps[k];
}

// --close-gap given in metres: a finite number > 0.
double ParsePositiveMetres(const std::string& text) {
  std::size_t used = 0;
  double v = std::nan("");
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
  }
  if (used != text.size() || !std::isfinite(v) || v <= 0) {
    throw InputError({text, 0, "--close-gap"}, "expected auto, off or a gap in metres > 0");
  }
  return v;
}

constexpr int kHoldSteps = 10;  // steps the grid's observations are held (1 s): the filter's time to react

// Expected acceleration sum_a pi(a) m_a of a policy.
double ExpectedAcceleration(const Eigen::VectorXd& policy, const Eigen::VectorXd& means) { return policy.dot(means); }

// The policy over a (gap, closing speed) grid for both models; returns its summary and writes the CSV text.
struct PolicyGrid {
  std::string csv;
  std::string image_before, image_after;  // gnuplot matrix data ("x y value" rows, blank line per gap)
  int near_crash_points = 0, harder_braking = 0;
  double mean_accel_before = 0, mean_accel_after = 0, mean_danger_belief = 0, outside_max_change = 0;
  // The close-gap region's points of the grid (gap <= close gap, closing below min_closing), when added.
  int close_points = 0;
  double close_accel_before = 0, close_accel_after = 0, close_belief = 0;
};

// b(s*) + b(s_c): the belief in the added states.
double AddedBelief(const std::vector<int>& added_states, const Eigen::VectorXd& belief) {
  double b = 0;
  for (int d : added_states) b += belief[d];
  return b;
}

// The learned and the edited model, each holding an observation for kHoldSteps from its prior.
struct BeforeAndAfter {
  const models::AidaLayout& before_layout;
  const models::AidaPlan& before;
  const Eigen::VectorXd& means_before;
  const models::NearCrashEdit& edit;
  const models::AidaPlan& after;
  const models::InputScaling& scaling;
  const std::vector<int> danger_states = edit.added_states();

  struct Response {
    double accel_before_mps2, accel_after_mps2;  // expected accelerations of the held policies
    double danger_belief;                        // b(near-crash states) of the edited model
    Eigen::VectorXd belief_after;
  };
  // `physical`: (gap, rel_speed, tau^-1).
  Response Respond(const Eigen::Vector3d& physical) const {
    const Eigen::Vector3d z = (physical - scaling.mean).cwiseQuotient(scaling.sd);
    const auto rb = models::RespondToHeldObservation(before_layout, before, z, kHoldSteps);
    auto ra = models::RespondToHeldObservation(edit.layout, after, z, kHoldSteps);
    return {ExpectedAcceleration(rb.policy, means_before), ExpectedAcceleration(ra.policy, edit.action_means_mps2),
            AddedBelief(danger_states, ra.belief), std::move(ra.belief)};
  }
};

// A row of policy_grid.csv; `region`: 0 outside, 1 near-crash, 2 close gap, 3 opening.
std::string GridRow(double gap_m, double rel_speed_mps, double tau_inv_per_s, int region, const BeforeAndAfter::Response& r) {
  return fmt::format("{:.4g},{:.4g},{:.5g},{},{:.5g},{:.5g},{:.4g}\n", gap_m, rel_speed_mps, tau_inv_per_s, region, r.accel_before_mps2,
                     r.accel_after_mps2, r.danger_belief);
}

PolicyGrid EvaluateGrid(const EditArgs& a, const BeforeAndAfter& held) {
  const models::NearCrashEdit& edit = held.edit;
  const models::NearCrashRegion& r = edit.region;
  PolicyGrid g;
  g.csv = "gap_m,rel_speed_mps,tau_inv_per_s,near_crash,expected_accel_before_mps2,expected_accel_after_mps2,danger_belief\n";
  std::ostringstream image_before, image_after;
  for (int i = 0; i < a.grid; ++i) {
    const double gap = r.min_gap_m + (r.max_gap_m - r.min_gap_m) * i / (a.grid - 1);
    for (int j = 0; j < a.grid; ++j) {
      const double closing = r.max_closing_mps * j / (a.grid - 1);
      const features::CarFollowingObservation o = features::ObserveGap(gap, 10.0, 10.0 - closing, r.lead_width_m);
      const BeforeAndAfter::Response response = held.Respond(Eigen::Vector3d(o.gap_m, o.rel_speed_mps, o.tau_inv_per_s));
      const double eb = response.accel_before_mps2, ea = response.accel_after_mps2, danger = response.danger_belief;
      const bool inside = r.Contains(gap, -closing);
      // Gaps below the close gap that close slower than the region's min_closing: edited on purpose too.
      const bool close = edit.close_gap.state >= 0 && gap <= a.edit.close_gap_m && closing < r.min_closing_mps;
      g.csv += GridRow(gap, -closing, o.tau_inv_per_s, inside ? 1 : (close ? 2 : 0), response);
      image_before << fmt::format("{:.4g} {:.4g} {:.5g}\n", gap, closing, eb);
      image_after << fmt::format("{:.4g} {:.4g} {:.5g}\n", gap, closing, ea);
      if (inside) {
        ++g.near_crash_points;
        g.harder_braking += ea < eb ? 1 : 0;
        g.mean_accel_before += eb;
        g.mean_accel_after += ea;
        g.mean_danger_belief += danger;
      } else if (close) {
        ++g.close_points;
        g.close_accel_before += eb;
        g.close_accel_after += ea;
        g.close_belief += danger;
      } else {
        g.outside_max_change = std::max(g.outside_max_change, std::abs(ea - eb));
      }
    }
    image_before << "\n";
    image_after << "\n";
  }
  if (g.near_crash_points > 0) {
    g.mean_accel_before /= g.near_crash_points;
    g.mean_accel_after /= g.near_crash_points;
    g.mean_danger_belief /= g.near_crash_points;
  }
  if (g.close_points > 0) {
    g.close_accel_before /= g.close_points;
    g.close_accel_after /= g.close_points;
    g.close_belief /= g.close_points;
  }
  g.image_before = image_before.str();
  g.image_after = image_after.str();
  return g;
}

// The policy held on the opening region's grid (a leader pulling away at the region's gaps and speeds), for
// both models: with s_o the edited car should drive on as the learned one did.
struct OpeningGrid {
  int points = 0;
  double mean_accel_before = 0, mean_accel_after = 0, max_abs_change = 0;
  double mean_opening_belief = 0, mean_danger_belief = 0;  // b(s_o), b(near-crash states)
};

// Appends its rows to `csv` (policy_grid.csv's columns, near_crash = 3).
OpeningGrid EvaluateOpeningGrid(const BeforeAndAfter& held, std::string& csv) {
  const models::NearCrashEdit& edit = held.edit;
  OpeningGrid g;
  const Eigen::Matrix3Xd physical = models::OpeningObservations(edit.region, 20);
  for (Eigen::Index k = 0; k < physical.cols(); ++k) {
    const BeforeAndAfter::Response response = held.Respond(physical.col(k));
    g.mean_accel_before += response.accel_before_mps2;
    g.mean_accel_after += response.accel_after_mps2;
    g.max_abs_change = std::max(g.max_abs_change, std::abs(response.accel_after_mps2 - response.accel_before_mps2));
    if (edit.opening.state >= 0) g.mean_opening_belief += response.belief_after[edit.opening.state];
    g.mean_danger_belief += response.danger_belief;
    csv += GridRow(physical(0, k), physical(1, k), physical(2, k), 3, response);
  }
  g.points = static_cast<int>(physical.cols());
  for (double* mean : {&g.mean_accel_before, &g.mean_accel_after, &g.mean_opening_belief, &g.mean_danger_belief}) *mean /= std::max(1, g.points);
  return g;
}

// Renders the two heat maps with gnuplot (script and data kept in the report folder).
void RenderGrid(const fs::path& dir, const PolicyGrid& g, const models::NearCrashRegion& r, double strongest_brake) {
  const fs::path before = dir / "policy_grid_before.dat", after = dir / "policy_grid_after.dat", script = dir / "policy_grid.gp";
  const fs::path boundary = dir / "policy_grid_boundary.dat";
  const fs::path png = dir / "policy_grid.png", tmp = TemporaryPathFor(png);
  WriteFileAtomically(before, [&](std::ostream& os) { os << g.image_before; });
  WriteFileAtomically(after, [&](std::ostream& os) { os << g.image_after; });
  // The region's boundary d = d_max(closing) inside the plotted range, as a polyline (z = 0 on the map).
  WriteFileAtomically(boundary, [&](std::ostream& os) {
    constexpr int kPoints = 200;
    for (int k = 0; k <= kPoints; ++k) {
      const double closing = r.min_closing_mps + (r.max_closing_mps - r.min_closing_mps) * k / kPoints, gap = r.BoundaryGap(closing);
      if (gap >= r.min_gap_m && gap <= r.max_gap_m) os << fmt::format("{:.4g} {:.4g} 0\n", gap, closing);
    }
  });
  std::ostringstream gp;
  gp << "set terminal pngcairo enhanced size 1100,460 font 'DejaVu Sans,10'\n"
     << fmt::format("set output '{}'\n", tmp.string())
     << "set multiplot layout 1,2 title 'AIDA policy over near-crash observations, held for 1 s: expected acceleration (m/s^2)'\n"
     << "set xlabel 'gap d (m)'\nset ylabel 'closing speed -dv (m/s)'\nset view map\n"
     << fmt::format("set cbrange [{:.3g}:{:.3g}]\n", strongest_brake, 1.0)
     << "set palette defined (0 '#b2182b', 0.5 '#f7f7f7', 1 '#2166ac')\n"
     << fmt::format("set xrange [{}:{}]\nset yrange [0:{}]\n", r.min_gap_m, r.max_gap_m, r.max_closing_mps)
     << "set key top left opaque\n"
     << fmt::format("set title 'learned'\nsplot '{}' using 1:2:3 with pm3d notitle, '{}' using 1:2:3 with lines lw 2 dt 2 lc rgb 'black' title '{}'\n",
                    before.string(), boundary.string(), r.Describe())
     << fmt::format("set title 'edited'\nsplot '{}' using 1:2:3 with pm3d notitle, '{}' using 1:2:3 with lines lw 2 dt 2 lc rgb 'black' title '{}'\n",
                    after.string(), boundary.string(), r.Describe())
     << "unset multiplot\nunset output\n";
  WriteFileAtomically(script, [&](std::ostream& os) { os << gp.str(); });
  const fs::path log = dir / "policy_grid.log";
  const int status = WaitForExit(SpawnWithLog({"/usr/bin/gnuplot", script.string()}, log, false));
  if (status != 0 || !fs::exists(tmp)) {
    throw InputError({script.string(), 0, ""}, fmt::format("gnuplot failed (exit {}), see {}", status, log.string()));
  }
  fs::rename(tmp, png);
}

// How many learned parameters the edit changed (the edit keeps them: 0 unless it is broken), the largest
// change of a learned state's policy pi(.|b = e_s), of T[a](s, s') and of P~(s) (learned s, s', learned a),
// and the largest probability a learned state's policy gives the emergency brake.
nlohmann::json LearnedChanges(const models::AidaLayout& layout, const Eigen::VectorXd& edit_theta_before, const models::AidaPlan& before,
                              const models::NearCrashEdit& edit, const models::AidaPlan& after) {
  const int S = layout.num_states, A = layout.num_actions, offset = edit.action_offset;
  double policy = 0, emergency = 0, transition = 0, preference = 0, initial = 0;
  Eigen::VectorXd pb, pa;
  for (int s = 0; s < S; ++s) {
    models::SoftmaxInto(before.q1().row(s).transpose(), pb);
    models::SoftmaxInto(after.q1().row(s).transpose(), pa);
    policy = std::max(policy, (pb - pa.tail(A)).cwiseAbs().maxCoeff());
    if (offset > 0) emergency = std::max(emergency, pa[0]);
    preference = std::max(preference, std::abs(std::exp(before.log_preference[s]) - std::exp(after.log_preference[s])));
    initial = std::max(initial, std::abs(before.initial[s] - after.initial[s]));
  }
  for (int a = 0; a < A; ++a) {
    transition = std::max(transition, (before.transition[a] - after.transition[a + offset].topLeftCorner(S, S)).cwiseAbs().maxCoeff());
  }
  // Learned parameters at their places in the edited vector (Widen of a vector of ones marks them).
  const Eigen::VectorXd learned_at = models::Widen(layout, edit_theta_before, edit.layout, offset);
  const Eigen::VectorXd is_learned = models::Widen(layout, Eigen::VectorXd::Ones(edit_theta_before.size()), edit.layout, offset);
  long changed = 0;
  for (Eigen::Index k = 0; k < is_learned.size(); ++k) changed += is_learned[k] != 0 && learned_at[k] != edit.parameters[k] ? 1 : 0;
  return {{"learned_parameters_changed", changed},
          {"max_abs_change_transition_probability", transition},
          {"max_abs_change_preference", preference},
          {"max_abs_change_prior", initial},
          {"max_abs_change_state_policy", policy},
          {"max_emergency_brake_probability_of_a_state_policy", emergency}};
}

// Action log-likelihood per step and the share of steps whose belief puts > 0.5 on s*, on a dataset split.
struct DataEffect {
  Eigen::Index steps = 0;
  double log_likelihood_before = 0, log_likelihood_after = 0, danger_share = 0;
};

DataEffect OnData(const preprocess::Dataset& dataset, preprocess::Split split, const model_io::ModelFile& model,
                  const models::AidaLayout& before_layout, const model_io::ModelFile& edited, const models::NearCrashEdit& edit) {
  std::vector<const preprocess::Episode*> episodes;
  for (const auto& e : dataset.episodes) {
    if (e.split == split) episodes.push_back(&e);
  }
  DataEffect d;
  if (episodes.empty()) return d;
  // Each model's action labels come from its own discretisation (the edit may add a component).
  const auto batch_of = [&](const model_io::ModelFile& m, int num_actions) {
    const auto sequences = training::AidaSequences(training::MakeTrainingEpisodes(episodes, m.discretisation), m.discretisation.normalisation);
    std::vector<int> all(sequences.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    return models::MakeAidaBatch(sequences, all, num_actions);
  };
  models::AidaObjective learned_objective(before_layout, {1.0}), edited_objective(edit.layout, {1.0});
  const auto vb = learned_objective.Evaluate(model.parameters, batch_of(model, before_layout.num_actions), nullptr);
  const models::AidaBatch edited_batch = batch_of(edited, edit.layout.num_actions);
  const auto va = edited_objective.Evaluate(edit.parameters, edited_batch, nullptr);
  d.steps = edited_batch.num_columns();
  d.log_likelihood_before = vb.policy_log_likelihood / static_cast<double>(d.steps);
  d.log_likelihood_after = va.policy_log_likelihood / static_cast<double>(d.steps);
  Eigen::ArrayXd danger = Eigen::ArrayXd::Zero(d.steps);
  for (int s : edit.added_states()) danger += edited_objective.beliefs().row(s).head(d.steps).transpose().array();
  d.danger_share = (danger > 0.5).cast<double>().mean();
  return d;
}

nlohmann::json ToJson(const DataEffect& d) {
  return {{"steps", d.steps},
          {"action_log_likelihood_per_step_before", d.log_likelihood_before},
          {"action_log_likelihood_per_step_after", d.log_likelihood_after},
          {"share_of_steps_in_near_crash_state", d.danger_share}};
}

// The --opening-response names.
const std::map<std::string, models::OpeningResponse>& OpeningResponses() {
  static const std::map<std::string, models::OpeningResponse> names{{"accelerate", models::OpeningResponse::kAccelerate},
                                                                     {"learned", models::OpeningResponse::kLearned}};
  return names;
}

std::string OpeningResponseName(models::OpeningResponse r) {
  for (const auto& [name, response] : OpeningResponses()) {
    if (response == r) return name;
  }
  return "?";
}

// Per action, the probability of leaving `states` for a learned state, T[w](d, learned) summed, averaged
// over the states d: for the near-crash states the direct edit's e_w, or what the demonstrations taught.
std::vector<double> EscapePerAction(int learned_states, const models::NearCrashEdit& edit, const models::AidaPlan& after,
                                    const std::vector<int>& states) {
  std::vector<double> escape(edit.layout.num_actions, 0.0);
  for (int w = 0; w < edit.layout.num_actions; ++w) {
    for (int d : states) escape[w] += after.transition[w].row(d).head(learned_states).sum() / static_cast<double>(states.size());
  }
  return escape;
}

// The training split's AIDA sequences, labelled with `model`'s discretisation.
std::vector<models::AidaSequence> TrainingSequences(const preprocess::Dataset& dataset, const model_io::ModelFile& model) {
  std::vector<const preprocess::Episode*> episodes;
  for (const auto& e : dataset.episodes) {
    if (e.split == preprocess::Split::kTrain) episodes.push_back(&e);
  }
  return training::AidaSequences(training::MakeTrainingEpisodes(episodes, model.discretisation), model.discretisation.normalisation);
}

// The edited model file: the learned one with the edit's layout and parameters and, with an emergency brake,
// its discretisation extended by that component (first, as the mixture sorts by mean; weight 1e-6 so the
// data's labels stay those of the learned components; the widest learned variance).
model_io::ModelFile EditedModelFile(const model_io::ModelFile& model, const models::NearCrashEdit& edit) {
  model_io::ModelFile edited = model;
  edited.hyperparameters["num_states"] = edit.layout.num_states;
  edited.parameters = edit.parameters;
  if (edit.action_offset > 0) {
    constexpr double kWeight = 1e-6;
    models::GaussianMixture1d& m = edited.discretisation.mixture;
    const models::GaussianMixture1d learned = m;
    const Eigen::Index k = learned.num_components();
    m.means = edit.action_means_mps2;
    m.weights.resize(k + 1);
    m.weights << kWeight, learned.weights * (1 - kWeight);
    m.variances.resize(k + 1);
    m.variances << learned.variances.maxCoeff(), learned.variances;
    edited.discretisation.id = model_io::DiscretisationId(edited.discretisation);
    edited.discretisation.bic_curve = nlohmann::json();
  }
  return edited;
}

int RunEdit(EditArgs a) {
  if (a.close_gap != "auto" && a.close_gap != "off") a.edit.close_gap_m = ParsePositiveMetres(a.close_gap);
  try {
    a.edit.Validate();
  } catch (const std::invalid_argument& e) {
    throw InputError({"", 0, "options"}, e.what());
  }
  if (a.grid < 2) throw InputError({"", 0, "--grid"}, "the grid needs at least 2 points per axis");
  const bool by_demonstration = a.method == "demonstration";
  if (by_demonstration) {
    try {
      a.demonstration.Validate();
    } catch (const std::invalid_argument& e) {
      throw InputError({"", 0, "demonstration options"}, e.what());
    }
    if (a.data.empty()) throw InputError({"", 0, "--data"}, "--method demonstration fine-tunes on the training episodes: give --data");
  }
  if (fs::path(a.out).extension() != ".json") throw InputError({a.out, 0, "--out"}, "the edited model file must end in .json");
  if (fs::absolute(a.out) == fs::absolute(a.model)) throw InputError({a.out, 0, "--out"}, "would overwrite the model being edited");
  if (a.report.empty()) a.report = (fs::path(a.out).parent_path() / (fs::path(a.out).stem().string() + "_edit")).string();
  RequireWritableFile(a.out, "--out");
  RequireWritableDirectory(a.report, "--report");
  if (!fs::exists("/usr/bin/gnuplot")) {
    throw InputError({"/usr/bin/gnuplot", 0, ""}, "gnuplot is not installed (bash tools/install-deps.sh installs gnuplot-nox)");
  }

  const model_io::ModelFile model = model_io::ReadModelFile(a.model);
  if (model.model_type != "aida") {
    throw InputError({a.model, 0, "model_type"}, "edit needs an AIDA model, this is '" + model.model_type + "'");
  }
  const auto& d = model.discretisation;
  const models::AidaLayout layout = model_io::AidaLayoutOf(model.hyperparameters, static_cast<int>(d.mixture.num_components()), a.model);
  if (layout.covariance == models::CovarianceType::kTied) {
    throw InputError({a.model, 0, "hyperparameters.covariance"}, "a tied covariance has no per-state block for a near-crash state");
  }
  if (d.mixture.means.minCoeff() >= 0 && a.edit.emergency_brake_mps2 == 0) {
    throw InputError({a.model, 0, "discretisation"}, "no action of the discretisation brakes (add one with --emergency-brake)");
  }
  if (a.edit.emergency_brake_mps2 > 0 && -a.edit.emergency_brake_mps2 >= d.mixture.means.minCoeff()) {
    throw InputError({a.model, 0, "--emergency-brake"},
                     fmt::format("{} m/s^2 is no stronger than the learned strongest brake {:.3g} m/s^2", a.edit.emergency_brake_mps2,
                                 d.mixture.means.minCoeff()));
  }
  if (a.edit.opening && a.edit.opening_response == models::OpeningResponse::kAccelerate && d.mixture.means.maxCoeff() <= 0) {
    throw InputError({a.model, 0, "discretisation"},
                     "no action of the discretisation accelerates, so the opening state cannot be left by accelerating "
                     "(--opening-response learned, or --no-opening)");
  }
  const std::optional<preprocess::Dataset> dataset = a.data.empty() ? std::nullopt : std::optional(preprocess::ReadDataset(a.data));
  if (a.close_gap == "auto" && dataset) {
    a.edit.close_gap_m = std::min(TrainingGapQuantile(*dataset, kCloseGapQuantile, a.data), a.edit.region.max_gap_m);
  }

  const models::InputScaling scaling = model_io::InputScalingOf(d);
  models::NearCrashEdit edit = models::EditForNearCrash(layout, model.parameters, scaling, d.mixture.means, a.edit);
  nlohmann::json demonstration_report;
  if (by_demonstration) {
    const auto& hp = model.hyperparameters;
    const models::AidaObjectiveWeights weights{hp.value("lambda", training::kDefaultLambda), hp.value("prediction_steps", 0),
                                               hp.value("prediction_weight", 0.0)};
    const training::DemonstrationEditResult r = training::EditByDemonstration(
        layout, model.parameters, edit, scaling, TrainingSequences(*dataset, EditedModelFile(model, edit)), weights, a.demonstration);
    if (!r.parameters.allFinite()) {
      throw InputError({a.model, 0, "--method demonstration"}, "the fine-tuning diverged (non-finite parameters); nothing written");
    }
    edit.parameters = r.parameters;
    demonstration_report = {{"demonstrations", r.demonstrations},
                            {"demonstration_steps", r.demonstration_steps},
                            {"tuned_parameters", r.tuned_parameters},
                            {"epochs", a.demonstration.epochs},
                            {"grid", a.demonstration.grid},
                            {"hold_steps", a.demonstration.hold_steps},
                            {"initial_escape", a.demonstration.initial_escape},
                            {"learning_rate", a.demonstration.learning_rate},
                            {"seed", a.demonstration.seed},
                            {"lambda", weights.lambda},
                            {"train_loss_first_epoch", r.train.train_loss.front()},
                            {"train_loss_last_epoch", r.train.train_loss.back()},
                            {"wall_s", r.train.wall_s}};
  }
  models::AidaPlan before, after;
  models::ComputePlan(layout, model.parameters.data(), before);
  models::ComputePlan(edit.layout, edit.parameters.data(), after);
  const BeforeAndAfter held{layout, before, d.mixture.means, edit, after, scaling};
  PolicyGrid grid = EvaluateGrid(a, held);
  const OpeningGrid opening = EvaluateOpeningGrid(held, grid.csv);

  // Each near-crash band's state: its mean observation in physical units (through the inverse flow) and the
  // probability of the strongest brake with that observation held.
  nlohmann::json bands = nlohmann::json::array();
  for (std::size_t b = 0; b < edit.near_crash.size(); ++b) {
    const Eigen::VectorXd mean_z = models::InverseFlow(edit.layout, after, edit.near_crash[b].base_mean);
    const Eigen::Vector3d mean_physical = mean_z.cwiseProduct(scaling.sd) + scaling.mean;
    const Eigen::VectorXd policy = models::RespondToHeldObservation(edit.layout, after, mean_z, kHoldSteps).policy;
    bands.push_back({{"state", edit.near_crash[b].state},
                     {"closing_range_mps", {edit.bands[b].min_closing_mps, edit.bands[b].max_closing_mps}},
                     {"mean_observation", {{"gap_m", mean_physical[0]}, {"rel_speed_mps", mean_physical[1]}, {"tau_inv_per_s", mean_physical[2]}}},
                     {"region_points", edit.near_crash[b].num_region_points},
                     {"policy_strongest_brake", policy[0]}});
  }
  const model_io::ModelFile edited = EditedModelFile(model, edit);

  nlohmann::json report = {
      {"model", a.model}, {"edited_model", a.out},
      {"options", {{"trigger", edit.region.trigger == models::NearCrashTrigger::kTimeToCollision ? "ttc" : "drac"},
                   {"max_ttc_s", edit.region.max_ttc_s}, {"min_drac_mps2", edit.region.min_drac_mps2},
                   {"region", edit.region.Describe()}, {"gap_range_m", {edit.region.min_gap_m, edit.region.max_gap_m}},
                   {"closing_range_mps", {edit.region.min_closing_mps, edit.region.max_closing_mps}},
                   {"lead_width_m", edit.region.lead_width_m}, {"entry_probability", a.edit.entry_probability},
                   {"preference_gap_nats", a.edit.preference_gap_nats}, {"max_escape", a.edit.max_escape},
                   {"variance_floor", a.edit.variance_floor}}},
      {"learned_states", layout.num_states}, {"near_crash_state", edit.danger_state},
      {"close_gap", edit.close_gap.state < 0 ? nlohmann::json()
                                             : nlohmann::json{{"state", edit.close_gap.state}, {"gap_m", a.edit.close_gap_m},
                                                              {"source", a.close_gap == "auto" ? "0.1 % quantile of the training gaps" : "--close-gap"},
                                                              {"grid_points", grid.close_points},
                                                              {"mean_expected_accel_before_mps2", grid.close_accel_before},
                                                              {"mean_expected_accel_after_mps2", grid.close_accel_after},
                                                              {"mean_belief", grid.close_belief}}},
      {"near_crash_bands", bands},
      {"opening", {{"state", edit.opening.state >= 0 ? nlohmann::json(edit.opening.state) : nlohmann::json()},
                   {"response", edit.opening.state >= 0 ? nlohmann::json(OpeningResponseName(a.edit.opening_response)) : nlohmann::json()},
                   {"escape_probability_per_action",
                    edit.opening.state >= 0 ? nlohmann::json(EscapePerAction(layout.num_states, edit, after, {edit.opening.state})) : nlohmann::json()},
                   {"grid_points", opening.points}, {"hold_steps", kHoldSteps},
                   {"mean_expected_accel_before_mps2", opening.mean_accel_before},
                   {"mean_expected_accel_after_mps2", opening.mean_accel_after},
                   {"max_abs_change_mps2", opening.max_abs_change},
                   {"mean_opening_belief", opening.mean_opening_belief},
                   {"mean_near_crash_belief", opening.mean_danger_belief}}},
      {"method", a.method},
      {"demonstration", demonstration_report},
      {"escape_probability_per_action", EscapePerAction(layout.num_states, edit, after, edit.added_states())},
      {"action_means_mps2", std::vector<double>(edit.action_means_mps2.data(), edit.action_means_mps2.data() + edit.action_means_mps2.size())},
      {"emergency_brake_action", edit.action_offset > 0 ? nlohmann::json(0) : nlohmann::json()},
      {"added_parameters", edit.layout.num_parameters() - layout.num_parameters()},
      {"learned", LearnedChanges(layout, model.parameters, before, edit, after)},
      {"near_crash_grid", {{"points", grid.near_crash_points}, {"harder_braking_points", grid.harder_braking},
                           {"mean_expected_accel_before_mps2", grid.mean_accel_before}, {"mean_expected_accel_after_mps2", grid.mean_accel_after},
                           {"mean_near_crash_belief", grid.mean_danger_belief},
                           {"max_abs_change_outside_region_mps2", grid.outside_max_change}}}};
  if (dataset) {
    report["data"] = {{"dataset", a.data},
                      {"train", ToJson(OnData(*dataset, preprocess::Split::kTrain, model, layout, edited, edit))},
                      {"test", ToJson(OnData(*dataset, preprocess::Split::kTest, model, layout, edited, edit))}};
  }
  model_io::ModelFile written = edited;
  written.training["edit"] = report;
  WriteFileAtomically(fs::path(a.report) / "policy_grid.csv", [&](std::ostream& os) { os << grid.csv; });
  WriteJsonFile(fs::path(a.report) / "edit.json", report, 2);
  RenderGrid(a.report, grid, edit.region, edit.action_means_mps2.minCoeff());
  model_io::WriteModelFile(a.out, written);

  if (by_demonstration) {
    fmt::print("aida edit by demonstration: {} synthetic near-crash demonstrations ({} steps) with the training episodes; {} added "
               "parameters tuned over {} epochs from an uninformed start (loss {:.4f} -> {:.4f} per step, {:.1f} s)\n",
               demonstration_report["demonstrations"].get<int>(), demonstration_report["demonstration_steps"].get<int>(),
               demonstration_report["tuned_parameters"].get<int>(), a.demonstration.epochs,
               demonstration_report["train_loss_first_epoch"].get<double>(), demonstration_report["train_loss_last_epoch"].get<double>(),
               demonstration_report["wall_s"].get<double>());
  }
  fmt::print("aida edit: {} -> {} ({} learned states + near-crash states {}-{}{}{}; {} parameters added, {} learned parameters changed)\n",
             a.model, a.out, layout.num_states, edit.danger_state, edit.danger_state + static_cast<int>(edit.near_crash.size()) - 1,
             edit.close_gap.state < 0 ? std::string() : fmt::format(" + close-gap state {}", edit.close_gap.state),
             edit.opening.state < 0 ? std::string() : fmt::format(" + opening state {}", edit.opening.state),
             edit.layout.num_parameters() - layout.num_parameters(),
             report["learned"]["learned_parameters_changed"].get<long>());
  for (const nlohmann::json& band : bands) {
    const nlohmann::json& m = band["mean_observation"];
    fmt::print("  near-crash state {} (closing {:.2g}-{:.2g} m/s): mean observation gap {:.2f} m, rel. speed {:.2f} m/s, 1/TTC {:.3f} 1/s; "
               "P(strongest brake {:.2f} m/s^2) = {:.3f}\n",
               band["state"].get<int>(), band["closing_range_mps"][0].get<double>(), band["closing_range_mps"][1].get<double>(),
               m["gap_m"].get<double>(), m["rel_speed_mps"].get<double>(), m["tau_inv_per_s"].get<double>(), edit.action_means_mps2[0],
               band["policy_strongest_brake"].get<double>());
  }
  const nlohmann::json& learned = report["learned"];
  fmt::print("  learned states: largest change of a transition probability {:.2g}, of a preference {:.2g}, of a state's policy {:.2g}"
             "; largest emergency-brake probability of a state's policy {:.2g}\n",
             learned["max_abs_change_transition_probability"].get<double>(), learned["max_abs_change_preference"].get<double>(),
             learned["max_abs_change_state_policy"].get<double>(), learned["max_emergency_brake_probability_of_a_state_policy"].get<double>());
  fmt::print("  near-crash grid ({} points, {}, held {} steps): expected accel {:.2f} -> {:.2f} m/s^2, "
             "harder braking at {} ({:.0f} %), mean b(s*) {:.2f}; outside the region the policy moved by <= {:.2g} m/s^2\n",
             grid.near_crash_points, edit.region.Describe(), kHoldSteps, grid.mean_accel_before, grid.mean_accel_after,
             grid.harder_braking, 100.0 * grid.harder_braking / std::max(1, grid.near_crash_points), grid.mean_danger_belief,
             grid.outside_max_change);
  fmt::print("  opening grid ({} points, leader pulling away, held {} steps): {}expected accel {:.2f} -> {:.2f} m/s^2 "
             "(moved by <= {:.2g}), mean b(near-crash states) {:.2f}\n",
             opening.points, kHoldSteps,
             edit.opening.state >= 0 ? fmt::format("opening state {} ({}), mean b(s_o) {:.2f}; ", edit.opening.state,
                                                   OpeningResponseName(a.edit.opening_response), opening.mean_opening_belief)
                                     : std::string("no opening state (--no-opening); "),
             opening.mean_accel_before, opening.mean_accel_after, opening.max_abs_change, opening.mean_danger_belief);
  if (edit.close_gap.state >= 0) {
    fmt::print("  close-gap state: gaps below {:.2f} m ({}) closing slower than {:.2g} m/s; on the grid ({} points, held {} steps) "
               "expected accel {:.2f} -> {:.2f} m/s^2, mean b(s_c + s*) {:.2f}\n",
               a.edit.close_gap_m, a.close_gap == "auto" ? "0.1 % quantile of the training gaps" : "--close-gap",
               edit.region.min_closing_mps, grid.close_points, kHoldSteps, grid.close_accel_before, grid.close_accel_after, grid.close_belief);
  } else if (a.close_gap == "auto") {
    fmt::print("  no close-gap state: --close-gap auto takes the gap from --data\n");
  }
  if (dataset) {
    for (const char* split : {"train", "test"}) {
      const nlohmann::json& s = report["data"][split];
      fmt::print("  {} data ({} steps): action log-likelihood per step {:.4f} -> {:.4f}, steps in the near-crash state {:.3f} %\n", split,
                 s["steps"].get<Eigen::Index>(), s["action_log_likelihood_per_step_before"].get<double>(),
                 s["action_log_likelihood_per_step_after"].get<double>(), 100.0 * s["share_of_steps_in_near_crash_state"].get<double>());
    }
  }
  fmt::print("  -> {}/{{edit.json, policy_grid.csv, policy_grid.png}}\n", a.report);
  return kExitOk;
}

}  // namespace

CommandRunner RegisterEdit(CLI::App& app) {
  auto a = std::make_shared<EditArgs>();
  CLI::App* cmd = app.add_subcommand("edit", "edit a trained AIDA so that near-crash observations make it brake (paper Sec. VI)");
  cmd->add_option("--model", a->model, "AIDA model file")->required();
  cmd->add_option("--out,-o", a->out, "edited model file (.json)")->required();
  cmd->add_option("--report", a->report, "folder of edit.json, policy_grid.csv/png (default: <out stem>_edit beside --out)");
  cmd->add_option("--data", a->data, "dataset: how often the edited belief enters the near-crash state, log-likelihood before/after");
  cmd->add_option("--method", a->method,
                  "direct (the added states' dynamics and preferences set from the structure) or demonstration (learned from "
                  "synthetic near-crash demonstrations by fine-tuning only them; needs --data)")
      ->check(CLI::IsMember({"direct", "demonstration"}))
      ->capture_default_str();
  training::DemonstrationEditOptions& dm = a->demonstration;
  cmd->add_option("--demo-epochs", dm.epochs, "demonstration: fine-tuning epochs")->check(aida::cli_checks::IntegerIn(1, 100000))->capture_default_str();
  cmd->add_option("--demo-grid", dm.grid, "demonstration: start points per axis of each added state's region")
      ->check(aida::cli_checks::IntegerIn(2, 100))
      ->capture_default_str();
  cmd->add_option("--demo-hold", dm.hold_steps, "demonstration: steps held after the closing stops")->capture_default_str();
  cmd->add_option("--demo-seed", dm.seed, "demonstration: seed of the fine-tuning's batches")->capture_default_str();
  models::NearCrashEditOptions& e = a->edit;
  cmd->add_option("--trigger", e.region.trigger,
                  "near-crash region: ttc (time to collision <= --max-ttc) or drac (the deceleration that avoids the contact "
                  ">= --min-drac)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, models::NearCrashTrigger>{
          {"ttc", models::NearCrashTrigger::kTimeToCollision}, {"drac", models::NearCrashTrigger::kRequiredDeceleration}}))
      ->default_str("ttc");
  cmd->add_option("--max-ttc", e.region.max_ttc_s, "near-crash (ttc): closing with time to collision <= this (s)")->capture_default_str();
  cmd->add_option("--min-drac", e.region.min_drac_mps2,
                  "near-crash (drac): closing^2 / (2 gap) >= this (m/s^2; 0: the learned strongest brake's magnitude)")
      ->capture_default_str();
  cmd->add_option("--min-closing", e.region.min_closing_mps, "near-crash: closing speed at least (m/s)")->capture_default_str();
  cmd->add_option("--entry-probability", e.entry_probability, "T(s, s*) of every learned state and action")->capture_default_str();
  cmd->add_option("--preference-gap", e.preference_gap_nats, "log P~(s*) below the least preferred learned state (nats)")->capture_default_str();
  cmd->add_option("--max-escape", e.max_escape, "T(s*, learned) under the strongest brake")->capture_default_str();
  cmd->add_option("--emergency-brake", e.emergency_brake_mps2, "add an action braking at this (m/s^2, > 0; 0: only the learned actions)")
      ->capture_default_str();
  cmd->add_option("--misuse", e.misuse, "T[E](s, s*) of a learned state s: an emergency stop without need is dangerous")->capture_default_str();
  cmd->add_option("--bands", e.near_crash_bands, "near-crash states, one per band of closing speed (equal in log closing speed)")
      ->check(aida::cli_checks::IntegerIn(1, 10))
      ->capture_default_str();
  cmd->add_option("--close-gap", a->close_gap,
                  "a second added state for gaps below this (m) that are not opening and close slower than --min-closing: the car holds "
                  "instead of creeping; auto: the training split's 0.1 % gap quantile (needs --data), off: none")
      ->capture_default_str();
  cmd->add_flag("--no-opening{false}", e.opening,
               "no opening state: a leader pulling away fast at close range is then explained by the fastest-closing near-crash state");
  cmd->add_option("--opening-response", e.opening_response,
                  "how the opening state responds: accelerate (it is left by the strongest learned acceleration, as a near-crash state "
                  "by the strongest brake) or learned (it moves as the learned states that explain its region)")
      ->transform(CLI::CheckedTransformer(OpeningResponses()))
      ->default_str("accelerate");
  cmd->add_option("--grid", a->grid, "points per axis of the before/after policy grid")->capture_default_str();
  cmd->get_option("--max-ttc")->check(aida::cli_checks::FinitePositive());
  cmd->get_option("--min-closing")->check(aida::cli_checks::FinitePositive());
  cmd->get_option("--min-drac")->check(aida::cli_checks::FiniteIn(0, 15));
  cmd->get_option("--entry-probability")->check(aida::cli_checks::FiniteIn(1e-12, 0.49));
  cmd->get_option("--preference-gap")->check(aida::cli_checks::FinitePositive());
  cmd->get_option("--max-escape")->check(aida::cli_checks::FiniteIn(1e-3, 0.999));
  cmd->get_option("--emergency-brake")->check(aida::cli_checks::FiniteIn(0, 15));
  cmd->get_option("--misuse")->check(aida::cli_checks::FiniteIn(1e-3, 0.999));
  cmd->get_option("--grid")->check(aida::cli_checks::IntegerIn(2, 1000));
  return [a] { return RunEdit(*a); };
}

}  // namespace aida::cli
