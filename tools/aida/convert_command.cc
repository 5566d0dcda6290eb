// `aida convert ngsim`: the field's trajectory data in the INTERACTION layout, so every later stage reads it
// unchanged (interaction/ngsim_convert.h):
//   <out>/maps/<scenario>.osm, <out>/maps/<scenario>.preprocess.json (every lanelet in group "dense"),
//   <out>/recorded_trackfiles/<scenario>/vehicle_tracks_NNN.csv (+ leads_vehicle_tracks_NNN.csv: NGSIM's Preceding, which
//   aida preprocess compares with its own lead detection), <out>/<scenario>.convert.json (summary).
// Every input is read and checked before anything is written.
#include <fmt/core.h>

#include <filesystem>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_file.h"
#include "interaction/ngsim_convert.h"
#include "preprocess/recorded_leads.h"

namespace aida::cli {
namespace {

namespace fs = std::filesystem;

struct ConvertArgs {
  std::vector<std::string> inputs;
  std::string out;
};

int RunConvertNgsim(const ConvertArgs& a) {
  std::vector<interaction::NgsimFile> files;
  for (const std::string& input : a.inputs) files.push_back(interaction::ReadNgsim(input));
  const std::vector<interaction::NgsimScenario> scenarios = interaction::ConvertNgsim(files);
  const fs::path out(a.out);
  fmt::print("aida convert ngsim: {} file(s) -> {} scenario(s) in {}\n", files.size(), scenarios.size(), out.string());
  for (const interaction::NgsimScenario& s : scenarios) {
    interaction::WriteLaneletOsm(out / "maps" / (s.name + ".osm"), s.ways, s.lanelets);
    WriteJsonFile(out / "maps" / (s.name + ".preprocess.json"),
                  {{"scenario", s.name}, {"groups", {{"dense", s.lanelet_ids}}}, {"split_group", "dense"}});
    nlohmann::json recordings = nlohmann::json::array();
    for (const interaction::NgsimRecording& r : s.recordings) {
      const fs::path tracks = out / "recorded_trackfiles" / s.name / (r.name + ".csv");
      interaction::WriteTrackCsv(tracks, r.rows);
      // NGSIM's own Preceding, for aida preprocess's cross-check of the lead detection.
      WriteFileAtomically(preprocess::RecordedLeadsPath(tracks), [&](std::ostream& os) {
        os << "track_id,frame_id,lead_track_id\n";
        for (std::size_t i = 0; i < r.rows.size(); ++i) os << r.rows[i].track_id << ',' << r.rows[i].frame_id << ',' << r.preceding_track_id[i] << '\n';
      });
      nlohmann::json summary = r.summary;
      summary["recording"] = r.name;
      recordings.push_back(summary);
      fmt::print("  {} {}: {} rows, {} vehicle ids -> {} tracks ({} split at frame gaps), repeats dropped {} identical / {} differing\n", s.name,
                 r.name, summary["rows"].get<long>(), summary["vehicle_ids"].get<long>(), summary["tracks"].get<long>(),
                 summary["split_at_frame_gaps"].get<long>(), summary["identical_repeats_dropped"].get<long>(),
                 summary["conflicting_repeats_dropped"].get<long>());
    }
    for (const auto& [lane, l] : s.lanes.items()) {
      fmt::print("  {} lane {} -> lanelet {}: centre y {:.2f} m, width {:.2f} m, x {:.1f}..{:.1f} m\n", s.name, lane, l["lanelet"].get<long>(),
                 l["centre_y_m"].get<double>(), l["width_m"].get<double>(), l["x_range_m"][0].get<double>(), l["x_range_m"][1].get<double>());
    }
    WriteJsonFile(out / (s.name + ".convert.json"), {{"scenario", s.name}, {"recordings", recordings}, {"lanes", s.lanes}});
    fmt::print("  next: aida preprocess --interaction-root {} --scenario {} --config {} --out {}.aidads\n", out.string(), s.name,
               (out / "maps" / (s.name + ".preprocess.json")).string(), s.name);
  }
  return kExitOk;
}

}  // namespace

CommandRunner RegisterConvert(CLI::App& app) {
  auto a = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand("convert", "convert other trajectory datasets to the INTERACTION layout");
  cmd->require_subcommand(1);
  CLI::App* ngsim = cmd->add_subcommand("ngsim", "NGSIM trajectories (original whitespace files or the open-data CSV)");
  ngsim->add_option("--input", a->inputs, "NGSIM trajectory file (repeatable)")->required()->check(CLI::ExistingFile);
  ngsim->add_option("--out,-o", a->out, "INTERACTION layout root to write")->required();
  return [a, ngsim] {
    if (ngsim->parsed()) return RunConvertNgsim(*a);
    return kExitUsage;
  };
}

}  // namespace aida::cli
