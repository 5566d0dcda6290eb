// `aida-sumo run`: a SUMO scenario (.sumocfg, or net + routes) in which the vehicles whose vType names a
// model (<param key="aida.model" .../>, --model TYPE=FILE) or a seeded --share of the others are driven by
// trained agents; everyone else by SUMO. Outputs in --out: summary.json (vehicles per model, collisions,
// throughput, speeds, headway quantiles, commanded-vs-realised clipping, contacts per million vehicle-km,
// envelope interventions per model), headways.csv (1 Hz samples of every vehicle), contacts.csv (every
// contact onset, explained: plugin/sumo/contacts.h), interventions.csv (with --safety envelope: every step
// in which the envelope replaced a command) and, with --fcd, controlled_fcd.csv (every controlled
// vehicle-step).
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>

#include "command.h"
#include "core/atomic_file.h"
#include "core/code_version.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/json_file.h"
#include "core/progress.h"
#include "dds/dds_publisher.h"
#include "evaluation/statistics.h"
#include "gui_view.h"
#include "streaming.h"
#include "sumo/agent_controller.h"
#include "sumo/envelope_audit.h"
#include "sumo/sumo_session.h"
#include "common/cli_checks.h"

namespace aida::sumo_cli {
namespace {

namespace fs = std::filesystem;

constexpr int kSampleEverySteps = 10;  // the traffic sample (speeds, headways, distance): 1 Hz at 0.1 s
constexpr double kHeadwayAboveSpeed_mps = 1.0;  // a time headway only for a moving car (gap / speed)

struct RunArgs {
  std::string config, net, routes, additional, out, share_model, share_vclass = "passenger", speed_mode = "model", safety = "none";
  bool gui = false;
  std::string colour_by = "model", gui_track, screenshot_dir, screenshot_format = "png";
  double gui_delay_ms = 0, screenshot_every_s = 0, gui_zoom = 0;
  std::vector<std::string> models, sumo_options;
  double share = 0, end_s = -1, envelope_margin_m = 0.5;
  std::string envelope_braking = "decel";
  std::string free_road = "law";
  std::string outside_support = "model";
  int lane_change_mode = -1, seed = 0;
  bool fcd = false, quiet = false, dds = false;
  int dds_domain = 0;
  double dds_wait_s = 0;
};

nlohmann::json Distribution(const std::vector<double>& v) {
  if (v.empty()) return {{"samples", 0}};
  return {{"samples", v.size()}, {"mean", std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size())},
          {"p10", evaluation::Quantile(v, 0.1)}, {"p50", evaluation::Quantile(v, 0.5)}, {"p90", evaluation::Quantile(v, 0.9)}};
}

// One model's steps outside its training support (sumo::SupportTally), with the bounds they were tested against.
nlohmann::json SupportJson(const sumo::SupportTally& t, const model_io::FeatureSupport& support) {
  if (!t.known) return {{"recorded", false}};
  const auto share = [&t](long n) { return t.steps > 0 ? static_cast<double>(n) / static_cast<double>(t.steps) : 0.0; };
  nlohmann::json features = nlohmann::json::object();
  for (int k = 0; k < model_io::kNumFeatures; ++k) {
    features[model_io::FeatureNames()[k]] = {{"low", support.low[k]}, {"high", support.high[k]},
                                              {"below_share", share(t.below[k])}, {"above_share", share(t.above[k])}};
  }
  return {{"recorded", true}, {"quantile", support.quantile}, {"car_following_steps", t.steps}, {"outside_steps", t.outside},
          {"outside_share", t.outside_share()}, {"law_steps", t.law_steps}, {"features", features}};
}

nlohmann::json Tally(const sumo::EnvelopeTally& t) {
  return {{"vehicle_steps", t.vehicle_steps}, {"above_safe_speed", t.above}, {"share", t.share()}};
}

int RunScenario(const RunArgs& a) {
  if (!a.out.empty()) RequireWritableDirectory(a.out, "--out");
  std::vector<std::string> args = sumo::PinnedSumoOptions(a.seed);
  if (!a.config.empty()) {
    args.insert(args.end(), {"-c", a.config});
  } else {
    if (a.net.empty() || a.routes.empty()) throw InputError({"command line", 0, "--net/--routes"}, "give -c CONFIG or --net and --routes");
    args.insert(args.end(), {"-n", a.net, "-r", a.routes});
    if (!a.additional.empty()) args.insert(args.end(), {"-a", a.additional});
  }
  args.insert(args.end(), a.sumo_options.begin(), a.sumo_options.end());
  sumo::ControllerOptions options;
  for (const std::string& m : a.models) {
    const std::size_t eq = m.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == m.size()) throw InputError({"--model", 0, m}, "expected VTYPE=MODEL_FILE");
    options.model_by_type[m.substr(0, eq)] = m.substr(eq + 1);
  }
  options.share = a.share;
  options.share_model = a.share_model;
  options.share_vclass = a.share_vclass == "all" ? "" : a.share_vclass;
  options.speed_mode = ParseSpeedMode(a.speed_mode);
  options.lane_change_mode = a.lane_change_mode;
  options.seed = static_cast<std::uint64_t>(a.seed);
  if (a.safety == "envelope") options.envelope_margin_m = a.envelope_margin_m;
  options.envelope_assumes_emergency = a.envelope_braking == "emergency";
  options.free_road_law = a.free_road == "law";
  options.outside_support_law = a.outside_support == "law";
  options.attach_from_id_list = a.gui;

  const bool screenshots = a.screenshot_every_s > 0;
  if (!a.gui && (screenshots || !a.gui_track.empty() || a.gui_delay_ms > 0 || a.gui_zoom > 0)) {
    throw InputError({"command line", 0, "--gui"}, "--screenshot-every, --gui-track, --gui-zoom and --gui-delay need --gui");
  }
  if (screenshots && a.screenshot_dir.empty()) throw InputError({"command line", 0, "--screenshot-dir"}, "--screenshot-every needs --screenshot-dir");
  if (screenshots) RequireWritableDirectory(a.screenshot_dir, "--screenshot-dir");
  const sumo_cli::ColourBy colour_by = ParseColourBy(a.colour_by);
  if (a.gui && a.gui_delay_ms > 0) args.insert(args.end(), {"--delay", fmt::format("{}", a.gui_delay_ms)});

  sumo::SumoSession session(args, a.gui);
  // A --model for a vType the scenario does not define would drive nothing: refused, with the known ones.
  const std::vector<std::string> types = session.traffic().TypeIds();
  for (const auto& [type, path] : options.model_by_type) {
    if (std::find(types.begin(), types.end(), type) == types.end()) {
      std::string known;
      for (const std::string& t : types) known += (known.empty() ? "" : ", ") + t;
      throw InputError({"--model", 0, type + "=" + path}, "the scenario has no vType '" + type + "' (it has: " + known + ")");
    }
  }
  sumo::AgentController controller(session.traffic(), options);  // fails here for a bad model
  AtomicFileWriter fcd, headways, contacts, interventions;
  if (!a.out.empty()) {
    fs::create_directories(a.out);
    headways.Open(fs::path(a.out) / "headways.csv");
    headways.stream() << "time_s,vehicle,controlled,speed_mps,gap_m,time_headway_s\n";
    contacts.Open(fs::path(a.out) / "contacts.csv");
    contacts.stream() << sumo::ContactCsvHeader();
    controller.set_contact_callback([&contacts](const sumo::Contact& c) { contacts.stream() << sumo::ContactCsvRow(c); });
    if (options.envelope_margin_m >= 0) {
      interventions.Open(fs::path(a.out) / "interventions.csv");
      interventions.stream() << "time_s,vehicle,leader,detail\n";
    }
    if (a.fcd) {
      fcd.Open(fs::path(a.out) / "controlled_fcd.csv");
      fcd.stream() << "time_s,vehicle,model,x_m,y_m,speed_mps,gap_m,rel_speed_mps,tau_inv_per_s,commanded_accel_mps2,realised_accel_mps2,leader\n";
    }
  }
  const auto write_fcd = [&fcd, &session](const sumo::ControlledStep& s) {
    const geometry::Point p = session.FrontPosition(*s.vehicle);
    fcd.stream() << fmt::format("{:.1f},{},{},{:.3f},{:.3f},{:.4f},{:.4f},{:.4f},{:.5f},{:.4f},{:.4f},{}\n", s.time_s, *s.vehicle,
                                fs::path(*s.model).stem().string(), p.x(), p.y(), s.speed_mps, s.observation.gap_m, s.observation.rel_speed_mps,
                                s.observation.tau_inv_per_s, s.commanded_accel_mps2, s.realised_accel_mps2, *s.leader);
  };
  const auto write_intervention = [&interventions](const sumo::ControllerEvent& e) {
    if (e.kind != sumo::ControllerEvent::Kind::kIntervention || !interventions.is_open()) return;
    interventions.stream() << fmt::format("{:.1f},{},{},{}\n", e.time_s, e.vehicle, e.other, e.detail);
  };
  // Streaming (--dds): every agent step, model metadata and agent/collision/intervention events.
  std::unique_ptr<dds::StepPublisher> publisher;
  // The GUI's view (colours, parameters, tracking, screenshots): only in GUI runs, and it only looks.
  std::optional<GuiView> gui;
  if (a.gui) gui.emplace(session, GuiOptions{colour_by, a.gui_track, a.gui_zoom, a.screenshot_every_s, a.screenshot_dir, a.screenshot_format});
  std::function<void(const sumo::ControlledStep&)> on_step;
  if (fcd.is_open() || gui) {
    on_step = [&](const sumo::ControlledStep& s) {
      if (fcd.is_open()) write_fcd(s);
      if (gui) gui->OnStep(s);
    };
  }
  if (a.dds) {
    publisher = std::make_unique<dds::StepPublisher>(
        dds::PublisherOptions{a.dds_domain, "aida-sumo", a.config.empty() ? a.net : a.config, static_cast<std::uint64_t>(a.seed), controller.step_s()});
    StreamController(controller, *publisher, on_step, write_intervention);
    if (a.dds_wait_s > 0 && !publisher->WaitForSubscriber(a.dds_wait_s)) fmt::print("  DDS: no subscriber after {:.1f} s; publishing anyway\n", a.dds_wait_s);
  } else {
    if (on_step) controller.set_step_callback(on_step);
    controller.set_event_callback(write_intervention);
  }
  const double begin_s = session.time_s();
  const long total_s = a.end_s > 0 ? static_cast<long>(a.end_s - begin_s) : 0;
  Progress progress("aida-sumo", total_s, "simulated s", !a.quiet);
  std::vector<double> speeds_all, speeds_controlled, headway_controlled, headway_sumo;
  // The envelope's condition applied to every driver's own speeds, at the 1 Hz sample (with --safety none
  // too): the reference for the intervention rate.
  sumo::EnvelopeAudit audit(a.envelope_margin_m, controller.step_s(), options.envelope_assumes_emergency);
  bool audit_pending = false;
  double sampled_vehicle_m = 0;  // distance driven by all vehicles, from the 1 Hz speed samples
  long arrived = 0, steps = 0, vehicle_steps = 0;
  const auto start = std::chrono::steady_clock::now();
  while (session.min_expected_vehicles() > 0 && (a.end_s < 0 || session.time_s() < a.end_s - 1e-9)) {
    ThrowIfInterrupted();  // SIGINT/SIGTERM: unwinds through the writers, which remove their temporary files
    controller.Step();
    if (audit_pending) audit.After(session.traffic());
    audit_pending = false;
    if (publisher) publisher->Flush();
    if (gui) gui->AfterStep(session.time_s());
    ++steps;
    arrived += session.ArrivedCount();
    vehicle_steps += session.VehicleCount();
    if (steps % kSampleEverySteps != 0) continue;
    // 1 Hz traffic sample: speeds and time headways of every vehicle.
    const double t = session.time_s();
    sumo::Traffic& traffic = session.traffic();
    for (const std::string& id : traffic.VehicleIds()) {
      const double v = traffic.Speed(id).value_or(0.0);
      const bool controlled = controller.controls(id);
      speeds_all.push_back(v);
      sampled_vehicle_m += v * kSampleEverySteps * controller.step_s();
      if (controlled) speeds_controlled.push_back(v);
      const sumo::LeaderReading leader = traffic.Leader(id, 100.0);
      if (leader.id.empty()) continue;
      const double gap_m = leader.gap_m;
      const double headway_s = v > kHeadwayAboveSpeed_mps ? gap_m / v : std::nan("");
      // The distributions are of car following as the training data define it (a leader within the
      // observation's 60 m, DESIGN.md sec. 3); the CSV keeps every sample. Measured (merging scenario, edited
      // AIDA, seed 1): 44 % of the model cars' samples had their leader 60-100 m ahead, which took the
      // median from 1.8 s to 3.8 s (SUMO's drivers 2.0 s to 2.8 s).
      if (v > kHeadwayAboveSpeed_mps && gap_m <= features::kNoLeadGap_m) (controlled ? headway_controlled : headway_sumo).push_back(headway_s);
      if (headways.is_open()) {
        headways.stream() << fmt::format("{:.1f},{},{},{:.3f},{:.3f},{:.3f}\n", t, id, controlled ? 1 : 0, v, gap_m, headway_s);
      }
    }
    audit.Before(traffic, [&controller](const std::string& id) { return controller.controls(id); });
    audit_pending = true;
    if (total_s > 0) progress.Update(std::min(total_s, static_cast<long>(t - begin_s)), fmt::format("{} vehicles", session.VehicleCount()));
  }
  progress.Finish();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double simulated_s = session.time_s() - begin_s;
  const sumo::ControllerSummary& s = controller.summary();

  nlohmann::json by_model = nlohmann::json::object(), interventions_by_model = nlohmann::json::object();
  nlohmann::json free_road_by_model = nlohmann::json::object(), support_by_model = nlohmann::json::object();
  for (const auto& [model, count] : s.vehicles_by_model) by_model[model] = count;
  for (const auto& [model, file] : controller.models()) support_by_model[model] = SupportJson(s.support_by_model.at(model), file->discretisation.support);
  for (const auto& [model, model_steps] : s.agent_steps_by_model) {
    const long n = s.interventions_by_model.at(model);  // the summary lists every model in both maps
    nlohmann::json by_vtype = nlohmann::json::object();
    for (const auto& [type_id, t] : s.by_model_and_type.at(model)) {
      by_vtype[type_id] = {{"envelope_braking_mps2", t.envelope_braking_mps2},
                           {"agent_steps", t.agent_steps},
                           {"interventions", t.interventions},
                           {"rate", t.agent_steps > 0 ? static_cast<double>(t.interventions) / static_cast<double>(t.agent_steps) : 0.0}};
    }
    interventions_by_model[model] = {{"agent_steps", model_steps},
                                     {"interventions", n},
                                     {"rate", model_steps > 0 ? static_cast<double>(n) / static_cast<double>(model_steps) : 0.0},
                                     {"by_vtype", by_vtype}};
    const long f = s.free_road_steps_by_model.at(model);
    free_road_by_model[model] = {{"agent_steps", model_steps},
                                 {"free_road_steps", f},
                                 {"share", model_steps > 0 ? static_cast<double>(f) / static_cast<double>(model_steps) : 0.0}};
  }
  const double vehicle_km = sampled_vehicle_m / 1000;
  const auto per_million_km = [vehicle_km](long n) { return vehicle_km > 0 ? 1e6 * static_cast<double>(n) / vehicle_km : 0.0; };
  nlohmann::json summary = {
      {"code_version", CodeVersion()},
      {"sumo_arguments", args},
      {"simulated_s", simulated_s},
      {"wall_s", wall_s},
      {"us_per_vehicle_step", vehicle_steps > 0 ? 1e6 * wall_s / static_cast<double>(vehicle_steps) : 0.0},
      {"vehicles_by_model", by_model},
      {"agent_steps", s.agent_steps},
      {"clipped_share", s.agent_steps > 0 ? static_cast<double>(s.clipped_steps) / static_cast<double>(s.agent_steps) : 0.0},
      {"released", {{"arrived", s.released_arrived}, {"teleported", s.released_teleported}, {"vanished", s.released_vanished}}},
      {"collisions", s.collisions},
      {"collisions_involving_controlled", s.controlled_collisions},
      {"contacts", {{"primary", s.primary_contacts},
                    {"secondary", s.secondary_contacts},
                    {"cut_in", s.cut_in_contacts},
                    {"sumo", s.collisions - s.primary_contacts - s.secondary_contacts - s.cut_in_contacts},
                    {"vehicle_km", vehicle_km},
                    {"per_million_vehicle_km", {{"all", per_million_km(s.collisions)},
                                                {"primary", per_million_km(s.primary_contacts)},
                                                {"secondary", per_million_km(s.secondary_contacts)},
                                                {"cut_in", per_million_km(s.cut_in_contacts)}}}}},
      {"bounded_share", s.agent_steps > 0 ? static_cast<double>(s.bounded_steps) / static_cast<double>(s.agent_steps) : 0.0},
      {"safety", a.safety},
      {"envelope", {{"margin_m", options.envelope_margin_m >= 0 ? nlohmann::json(options.envelope_margin_m) : nlohmann::json()},
                    {"assumed_braking", a.envelope_braking},
                    {"by_model", interventions_by_model},
                    // Every driver's own next speed against the same condition, sampled at 1 Hz.
                    {"audit", {{"margin_m", a.envelope_margin_m},
                               {"sample_every_s", kSampleEverySteps * controller.step_s()},
                               {"controlled", Tally(audit.controlled())},
                               {"sumo", Tally(audit.sumo())}}}}},
      {"free_road", {{"driver", a.free_road}, {"by_model", free_road_by_model}}},
      {"training_support", {{"driver", a.outside_support}, {"by_model", support_by_model}}},
      {"sumo_collisions_total", session.num_collisions()},
      {"arrived", arrived},
      {"throughput_veh_per_h", simulated_s > 0 ? 3600.0 * static_cast<double>(arrived) / simulated_s : 0.0},
      {"speed_mps", {{"all", Distribution(speeds_all)}, {"controlled", Distribution(speeds_controlled)}}},
      {"time_headway_s",
       {{"controlled", Distribution(headway_controlled)}, {"sumo", Distribution(headway_sumo)}, {"leader_within_m", features::kNoLeadGap_m}, {"above_speed_mps", kHeadwayAboveSpeed_mps}}},
      {"speed_mode", options.speed_mode},
      {"seed", a.seed}};
  if (publisher) {
    publisher->WaitUntilWritten();  // final counts
    summary["dds"] = {{"domain", a.dds_domain},
                      {"step_samples", publisher->samples()},
                      {"dropped_samples", publisher->dropped_samples()},
                      {"simulation_thread_s", publisher->simulation_thread_s()},
                      {"simulation_thread_share", wall_s > 0 ? publisher->simulation_thread_s() / wall_s : 0.0}};
  }
  fcd.Commit();
  headways.Commit();
  contacts.Commit();
  interventions.Commit();
  if (!a.out.empty()) WriteJsonFile(fs::path(a.out) / "summary.json", summary, 1);

  fmt::print("aida-sumo run: {:.0f} s simulated in {:.1f} s wall ({:.2f} us per vehicle-step), speed mode {}\n", simulated_s, wall_s,
             summary["us_per_vehicle_step"].get<double>(), options.speed_mode);
  fmt::print("  {:<44} {:>9}\n", "model", "vehicles");
  for (const auto& [model, count] : s.vehicles_by_model) fmt::print("  {:<44} {:>9}\n", model, count);
  fmt::print("  agent-steps {}, clipped (realised != commanded) {:.2f} %, released: {} arrived, {} teleported, {} vanished\n", s.agent_steps,
             100.0 * summary["clipped_share"].get<double>(), s.released_arrived, s.released_teleported, s.released_vanished);
  fmt::print("  collisions {} ({} involving model-driven vehicles); throughput {:.0f} veh/h\n", s.collisions, s.controlled_collisions,
             summary["throughput_veh_per_h"].get<double>());
  fmt::print("  contacts per million vehicle-km ({:.0f} vehicle-km): {:.1f} (primary {:.1f}, secondary {:.1f}, cut-in {:.1f}); commands "
             "bounded by the vType {:.2f} %\n",
             vehicle_km, per_million_km(s.collisions), per_million_km(s.primary_contacts), per_million_km(s.secondary_contacts),
             per_million_km(s.cut_in_contacts),
             100.0 * summary["bounded_share"].get<double>());
  if (options.envelope_margin_m >= 0) {
    for (const auto& [model, e] : interventions_by_model.items()) {
      fmt::print("  envelope on {}: {} interventions in {} agent-steps ({:.3f} %)\n", model, e["interventions"].get<long>(),
                 e["agent_steps"].get<long>(), 100.0 * e["rate"].get<double>());
      for (const auto& [type_id, t] : e["by_vtype"].items()) {
        fmt::print("    in vType {} (the envelope assumes {:g} m/s^2 braking): {:.3f} % of {} agent-steps\n", type_id,
                   t["envelope_braking_mps2"].get<double>(), 100.0 * t["rate"].get<double>(), t["agent_steps"].get<long>());
      }
    }
  }
  fmt::print("  envelope's condition ({} braking, 1 Hz sample): it would replace the driver's own speed on {:.2f} % of model-driven and "
             "{:.2f} % of SUMO drivers' steps\n",
             a.envelope_braking, 100.0 * audit.controlled().share(), 100.0 * audit.sumo().share());
  for (const auto& [model, f] : free_road_by_model.items()) {
    if (f["free_road_steps"].get<long>() == 0) continue;
    fmt::print("  free-road law (no leader within {:.0f} m) on {}: {:.2f} % of its agent-steps\n", features::kNoLeadGap_m, model,
               100.0 * f["share"].get<double>());
  }
  for (const auto& [model, t] : support_by_model.items()) {
    if (!t["recorded"].get<bool>()) {
      fmt::print("  training support of {}: not recorded in its model file (trained before it existed)\n", model);
      continue;
    }
    std::string detail;
    for (const auto& [feature, f] : t["features"].items()) {
      const double below = f["below_share"].get<double>(), above = f["above_share"].get<double>();
      if (below > 0) detail += fmt::format(", {} < {:.3g}: {:.2f} %", feature, f["low"].get<double>(), 100 * below);
      if (above > 0) detail += fmt::format(", {} > {:.3g}: {:.2f} %", feature, f["high"].get<double>(), 100 * above);
    }
    fmt::print("  outside its demonstrations ({:g}-{:g} quantiles of the training steps) on {}: {:.2f} % of its car-following steps{}{}\n",
               t["quantile"].get<double>(), 1 - t["quantile"].get<double>(), model, 100 * t["outside_share"].get<double>(), detail,
               a.outside_support == "law" ? "; driven there by the law" : "");
  }
  const auto mean_of = [](const nlohmann::json& d) { return d.contains("mean") ? d["mean"].get<double>() : std::nan(""); };
  fmt::print("  mean speed: all {:.2f} m/s, model-driven {:.2f} m/s; median time headway (leader within {:.0f} m): model-driven {:.2f} s, SUMO {:.2f} s\n",
             mean_of(summary["speed_mps"]["all"]), mean_of(summary["speed_mps"]["controlled"]), features::kNoLeadGap_m, evaluation::Quantile(headway_controlled, 0.5),
             evaluation::Quantile(headway_sumo, 0.5));
  if (publisher) {
    fmt::print("  DDS: {} step samples published on domain {} ({:.0f} payload bytes per sample), {} dropped by the writer thread; "
               "publishing took {:.2f} % of the simulation thread\n",
               publisher->samples(), a.dds_domain,
               publisher->samples() > 0 ? static_cast<double>(publisher->payload_bytes()) / static_cast<double>(publisher->samples()) : 0.0,
               publisher->dropped_samples(), 100.0 * summary["dds"]["simulation_thread_share"].get<double>());
  }
  if (!a.out.empty()) {
    fmt::print("  -> {}/{{summary.json, headways.csv, contacts.csv{}{}}}\n", a.out, interventions.is_open() ? ", interventions.csv" : "",
               a.fcd ? ", controlled_fcd.csv" : "");
  }
  if (gui) {
    // Every output is committed. sumo-gui's in-process close joins its event thread, which sometimes never
    // returns (measured: a finished 120 s run hung there), so a GUI run ends here without closing it.
    fmt::print("  gui: {} screenshot(s){}\n", gui->screenshots(), a.screenshot_dir.empty() ? "" : " in " + a.screenshot_dir);
    std::fflush(stdout);
    std::fflush(stderr);
    std::_Exit(kExitOk);
  }
  return kExitOk;
}

}  // namespace

CommandRunner RegisterRun(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "run a SUMO scenario with model-driven vehicles");
  cmd->add_option("-c,--config", a->config, "SUMO configuration (.sumocfg)");
  cmd->add_option("--net", a->net, "network file (instead of -c)");
  cmd->add_option("--routes", a->routes, "route/demand file (instead of -c)");
  cmd->add_option("--additional", a->additional, "additional files (with --net)");
  cmd->add_option("--model", a->models, "VTYPE=MODEL_FILE: vehicles of this vType are driven by the model (repeatable)");
  cmd->add_option("--share", a->share, "share of the other vehicles (of --share-vclass) driven by --share-model")->capture_default_str();
  cmd->add_option("--share-model", a->share_model, "model file for the share");
  cmd->add_option("--share-vclass", a->share_vclass, "vClass that joins the share, or 'all'")->capture_default_str();
  cmd->add_option("--speed-mode", a->speed_mode, "model (the model alone), safe (SUMO's safety envelope kept) or a SUMO speed mode")
      ->capture_default_str();
  cmd->add_option("--safety", a->safety, "none, or envelope: a minimal-intervention safe-following filter between every model and SUMO")
      ->check(CLI::IsMember({"none", "envelope"}))
      ->capture_default_str();
  cmd->add_option("--envelope-margin", a->envelope_margin_m, "standstill gap the envelope keeps behind a stopped leader, m")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--envelope-braking", a->envelope_braking,
                  "braking the envelope assumes the car can do: decel (its vType's, as Gipps and Krauss) or emergency (emergencyDecel: "
                  "later, harder, rarer interventions)")
      ->check(CLI::IsMember({"decel", "emergency"}))
      ->capture_default_str();
  cmd->add_option("--free-road", a->free_road,
                  "who drives a BC or AIDA car with no leader within 60 m, outside the car following its data holds: law (IDM's free-road "
                  "term with the vType's accel and SUMO's desired speed) or model (the model on the no-lead observation)")
      ->check(CLI::IsMember({"law", "model"}))
      ->capture_default_str();
  cmd->add_option("--outside-support", a->outside_support,
                  "who drives a BC or AIDA car whose observation lies outside its training data (the 0.1-99.9 % range per feature that "
                  "its model file records): model, or law (IDM with the vType's parameters behind the leader, as the free-road law)")
      ->check(CLI::IsMember({"law", "model"}))
      ->capture_default_str();
  cmd->add_option("--lane-change-mode", a->lane_change_mode, "SUMO lane-change mode of model-driven vehicles (-1: SUMO's default)")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "SUMO seed and the agents' sampling seed")->capture_default_str();
  cmd->add_flag("--gui", a->gui, "run in sumo-gui, in this process (needs a display: xvfb-run without one)");
  cmd->add_option("--colour-by", a->colour_by, "GUI: colour model-driven vehicles by model, belief-entropy or action")
      ->check(CLI::IsMember({"model", "belief-entropy", "action"}))
      ->capture_default_str();
  cmd->add_option("--gui-delay", a->gui_delay_ms, "GUI: delay per simulation step, ms")->check(aida::cli_checks::FiniteIn(0, 10000));
  cmd->add_option("--gui-track", a->gui_track, "GUI: follow this vehicle once it departs");
  cmd->add_option("--gui-zoom", a->gui_zoom, "GUI: zoom in percent (100: the whole network)")->check(aida::cli_checks::FiniteIn(1, 1e6));
  cmd->add_option("--screenshot-every", a->screenshot_every_s, "GUI: a screenshot every this many simulated seconds")
      ->check(aida::cli_checks::FinitePositive());
  cmd->add_option("--screenshot-dir", a->screenshot_dir, "GUI: folder of the screenshots (t<time>.<format>)");
  cmd->add_option("--screenshot-format", a->screenshot_format, "GUI: png, or bmp (uncompressed, for tools that read pixels)")
      ->check(CLI::IsMember({"png", "bmp"}))
      ->capture_default_str();
  cmd->add_option("--end", a->end_s, "stop at this simulation time (s); default: when no vehicles are left");
  cmd->add_option("--out,-o", a->out, "output directory (summary.json, headways.csv, controlled_fcd.csv)");
  cmd->add_flag("--fcd", a->fcd, "write every model-driven vehicle-step to controlled_fcd.csv");
  cmd->add_option("--sumo-option", a->sumo_options, "extra SUMO option, e.g. --sumo-option=--scale --sumo-option=1.5 (repeatable)")
      ->allow_extra_args(false);
  cmd->add_flag("--dds", a->dds, "publish every agent step, model metadata and events on Cyclone DDS (loopback config by default)");
  cmd->add_option("--dds-domain", a->dds_domain, "DDS domain id")->capture_default_str();
  cmd->add_option("--dds-wait", a->dds_wait_s, "wait up to this many seconds for a subscriber before simulating");
  cmd->add_flag("--quiet,-q", a->quiet, "no progress output");
  cmd->get_option("--share")->check(aida::cli_checks::FiniteIn(0, 1));
  cmd->get_option("--seed")->check(aida::cli_checks::Seed());
  cmd->get_option("--end")->check(aida::cli_checks::FinitePositive());
  cmd->get_option("--dds-domain")->check(aida::cli_checks::IntegerIn(0, 232));
  cmd->get_option("--dds-wait")->check(aida::cli_checks::FiniteIn(0, 86400));
  return [a] { return RunScenario(*a); };
}

}  // namespace aida::sumo_cli
