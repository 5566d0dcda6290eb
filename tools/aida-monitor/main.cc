// `aida-monitor`: subscribes to AIDA-SUMO's DDS topics and shows a live terminal view (vehicles, most
// likely state and belief entropy, action, gap, collisions), follows one vehicle with its belief as a bar
// chart, and records everything (--record DIR: steps.csv, events.csv, models.json, run.json, summary.json).
// Stops by itself with --count / --duration, or on SIGINT/SIGTERM. `aida-monitor plot` turns a recording
// into the paper's belief and action heat maps for one vehicle.
#include <fmt/compile.h>
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>

#include <CLI/CLI.hpp>

#include "common/cli_main.h"
#include "core/atomic_file.h"
#include "core/csv_table.h"
#include "core/error.h"
#include "core/json_file.h"
#include "subscriber.h"
#include "common/cli_checks.h"
#include "core/code_version.h"

namespace aida::monitor {
namespace {

namespace fs = std::filesystem;
std::atomic<bool> g_stop{false};

struct MonitorArgs {
  int domain = 0;
  long count = 0;
  double duration_s = 0, refresh_s = 1.0;
  std::string record, follow;
  bool quiet = false, reliable_steps = false;
};

double Entropy(const std::vector<float>& p) {
  double h = 0;
  for (float v : p) {
    if (v > 0) h -= v * std::log(static_cast<double>(v));
  }
  return h;
}

int Argmax(const std::vector<float>& v) {
  int best = -1;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (best < 0 || v[i] > v[best]) best = static_cast<int>(i);
  }
  return best;
}

// Appends v as space-separated values, each the shortest text that reads back as the same float.
void AppendJoined(fmt::memory_buffer& out, const std::vector<float>& v) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out.push_back(' ');
    fmt::format_to(fmt::appender(out), FMT_COMPILE("{}"), v[i]);
  }
}

int RunMonitor(const MonitorArgs& a) {
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  Subscriber sub(a.domain, a.reliable_steps);
  std::map<std::uint32_t, ModelInfo> models;
  std::map<std::string, StepSample> latest;
  RunInfo run;
  bool have_run = false;
  long steps = 0, collisions = 0, events = 0;
  AtomicFileWriter steps_csv, events_csv;
  if (!a.record.empty()) {
    steps_csv.Open(fs::path(a.record) / "steps.csv");
    events_csv.Open(fs::path(a.record) / "events.csv");
    steps_csv.stream() << "sim_time_ms,vehicle,sequence_number,model_id,gap_m,rel_speed_mps,tau_inv_per_s,speed_mps,action,"
                          "commanded_accel_mps2,realised_accel_mps2,free_road_law,envelope_intervened,belief,action_probabilities\n";
    events_csv.stream() << "sim_time_ms,kind,vehicle,other,detail\n";
  }
  fmt::memory_buffer rows;
  const auto write_rows = [&] {
    if (steps_csv.is_open()) steps_csv.stream().write(rows.data(), static_cast<std::streamsize>(rows.size()));
    rows.clear();
  };
  sub.on_model = [&](const ModelInfo& m) { models[m.model_id] = m; };
  sub.on_run = [&](const RunInfo& r) {
    run = r;
    have_run = true;
  };
  sub.on_step = [&](const StepSample& s) {
    ++steps;
    latest[s.vehicle] = s;
    if (steps_csv.is_open()) {
      // Rows are formatted into one buffer, written out every 64 KiB: no allocation per sample, so the
      // recording keeps up with 1000 vehicles' steps. Floats are written as the shortest text that reads
      // back as the received value (exact, and several times faster than a fixed precision).
      fmt::format_to(fmt::appender(rows), FMT_COMPILE("{},{},{},{},{},{},{},{},{},{},{},{:d},{:d},"), s.sim_time_ms, s.vehicle,
                     s.sequence_number, s.model_id, s.gap_m, s.rel_speed_mps, s.tau_inv_per_s, s.speed_mps, s.action, s.commanded_accel_mps2,
                     s.realised_accel_mps2, s.free_road_law, s.envelope_intervened);
      AppendJoined(rows, s.belief);
      rows.push_back(',');
      AppendJoined(rows, s.action_probabilities);
      rows.push_back('\n');
      if (rows.size() > (64 << 10)) write_rows();
    }
  };
  sub.on_event = [&](const EventSample& e) {
    ++events;
    collisions += e.kind == "collision";
    if (e.kind == "detach") latest.erase(e.vehicle);
    if (events_csv.is_open()) events_csv.stream() << fmt::format("{},{},{},{},{}\n", e.sim_time_ms, e.kind, e.vehicle, e.other, e.detail);
  };
  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  const auto start = std::chrono::steady_clock::now();
  auto last_view = start;
  std::size_t reported_qos = 0;
  while (!g_stop) {
    sub.Poll(50);
    const auto now = std::chrono::steady_clock::now();
    const double elapsed_s = std::chrono::duration<double>(now - start).count();
    for (const std::vector<std::string> qos = sub.incompatible_qos(); reported_qos < qos.size(); ++reported_qos) {
      std::fprintf(stderr, "aida-monitor: %s\n", qos[reported_qos].c_str());
    }
    if ((a.count > 0 && steps >= a.count) || (a.duration_s > 0 && elapsed_s >= a.duration_s)) break;
    if (a.quiet || std::chrono::duration<double>(now - last_view).count() < a.refresh_s) continue;
    last_view = now;
    std::uint64_t lost = 0, received = 0;
    for (const auto& [id, v] : sub.vehicles()) {
      lost += v.lost;
      received += v.received;
    }
    if (tty) fmt::print("\033[H\033[2J");
    fmt::print("aida-monitor  run {} ({}{}), {:.0f} s: {} step samples ({:.0f}/s), {} lost by sequence, {} collisions, {} models\n",
               have_run ? run.run_id : "?", have_run ? run.scenario : "no run info yet", have_run && !run.running ? ", ended" : "", elapsed_s,
               received, received / std::max(elapsed_s, 1e-3), lost, collisions, models.size());
    if (tty || !a.follow.empty()) {
      fmt::print("  {:<14} {:<8} {:>6} {:>8} {:>9} {:>8} {:>8} {:<8}\n", "vehicle", "model", "state", "H(b)", "action", "gap m", "v m/s", "driver");
      int shown = 0;
      for (const auto& [id, s] : latest) {
        if (++shown > 20) break;
        const auto m = models.find(s.model_id);
        const std::string type = m == models.end() ? "?" : m->second.model_type;
        const std::string action = s.action >= 0 && m != models.end() && s.action < static_cast<int>(m->second.action_means_mps2.size())
                                       ? fmt::format("{:+.2f}", m->second.action_means_mps2[s.action])
                                       : fmt::format("{:+.2f}", s.commanded_accel_mps2);
        // Who drove: the model, the free-road law (no leader within 60 m) or the envelope (it replaced the command).
        const char* driver = s.envelope_intervened ? "envelope" : s.free_road_law ? "law" : "model";
        fmt::print("  {:<14} {:<8} {:>6} {:>8.3f} {:>9} {:>8.2f} {:>8.2f} {:<8}\n", id, type, s.belief.empty() ? "-" : std::to_string(Argmax(s.belief)),
                   Entropy(s.belief), action, s.gap_m, s.speed_mps, driver);
      }
    }
    if (!a.follow.empty()) {
      const auto it = latest.find(a.follow);
      if (it == latest.end()) {
        fmt::print("  following {}: not driving now\n", a.follow);
      } else {
        fmt::print("  following {}: belief over states\n", a.follow);
        for (std::size_t k = 0; k < it->second.belief.size(); ++k) {
          fmt::print("  s{:<3} {:<40} {:.3f}\n", k, std::string(static_cast<std::size_t>(std::lround(40 * it->second.belief[k])), '#'),
                     it->second.belief[k]);
        }
      }
    }
    std::fflush(stdout);
  }
  // Summary and the recording.
  std::uint64_t lost = 0, received = 0;
  nlohmann::json per_vehicle = nlohmann::json::object();
  for (const auto& [id, v] : sub.vehicles()) {
    lost += v.lost;
    received += v.received;
    per_vehicle[id] = {{"received", v.received}, {"lost", v.lost}};
  }
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fmt::print("aida-monitor: {} step samples from {} vehicles in {:.1f} s, {} lost by sequence ({:.3f} %), {} events, {} collisions\n", received,
             sub.vehicles().size(), elapsed_s, lost, received + lost > 0 ? 100.0 * lost / static_cast<double>(received + lost) : 0.0, events,
             collisions);
  if (!a.record.empty()) {
    write_rows();
    steps_csv.Commit();
    events_csv.Commit();
    nlohmann::json model_list = nlohmann::json::array();
    for (const auto& [id, m] : models) {
      model_list.push_back({{"model_id", id}, {"model_file", m.model_file}, {"model_type", m.model_type}, {"num_states", m.num_states},
                            {"num_actions", m.num_actions}, {"action_means_mps2", m.action_means_mps2}, {"feature_names", m.feature_names}});
    }
    WriteJsonFile(fs::path(a.record) / "models.json", model_list, 1);
    if (have_run) {
      WriteJsonFile(fs::path(a.record) / "run.json", {{"run_id", run.run_id}, {"scenario", run.scenario}, {"seed", run.seed},
                                                      {"code_version", run.code_version}, {"step_s", run.step_s}, {"running", run.running}}, 1);
    }
    WriteJsonFile(fs::path(a.record) / "summary.json",
                  {{"received", received}, {"lost", lost}, {"events", events}, {"collisions", collisions}, {"duration_s", elapsed_s},
                   {"incompatible_qos", sub.incompatible_qos()}, {"vehicles", per_vehicle}},
                  1);
    fmt::print("  -> {}/{{steps.csv, events.csv, models.json, run.json, summary.json}}\n", a.record);
  }
  return sub.incompatible_qos().empty() ? kExitOk : kExitFailure;
}

}  // namespace

int RunPlot(const std::string& record, const std::string& vehicle, const std::string& out);

}  // namespace aida::monitor

int main(int argc, char** argv) {
  CLI::App app{"aida-monitor: live view and recording of AIDA-SUMO's DDS streams.", "aida-monitor"};
  app.set_version_flag("--version", aida::CodeVersion());
  aida::monitor::MonitorArgs a;
  app.add_option("--domain", a.domain, "DDS domain id")->capture_default_str();
  app.add_option("--count", a.count, "stop after this many step samples");
  app.add_option("--duration", a.duration_s, "stop after this many seconds");
  app.add_option("--record", a.record, "record everything into this directory");
  app.add_option("--follow", a.follow, "show this vehicle's belief as a bar chart");
  app.add_option("--refresh", a.refresh_s, "seconds between view updates")->capture_default_str();
  app.add_flag("--quiet,-q", a.quiet, "no live view (summary at the end only)");
  app.add_flag("--reliable-steps", a.reliable_steps, "request reliable step delivery (incompatible with the publisher; reported)");
  app.get_option("--domain")->check(aida::cli_checks::IntegerIn(0, 232));
  app.get_option("--count")->check(aida::cli_checks::IntegerIn(1));
  app.get_option("--duration")->check(aida::cli_checks::FinitePositive());
  app.get_option("--refresh")->check(aida::cli_checks::FinitePositive());
  std::string plot_record, plot_vehicle, plot_out;
  CLI::App* plot = app.add_subcommand("plot", "belief and action heat maps of one vehicle from a recording (PNG, gnuplot)");
  plot->add_option("--record", plot_record, "recording directory")->required();
  plot->add_option("--vehicle", plot_vehicle, "vehicle id")->required();
  plot->add_option("--out,-o", plot_out, "PNG to write")->required();
  return aida::cli_main::ParseAndRun(app, "aida-monitor", argc, argv, [&] {
    return plot->parsed() ? aida::monitor::RunPlot(plot_record, plot_vehicle, plot_out) : aida::monitor::RunMonitor(a);
  });
}
