// `aida convert ngsim|highd`: the field's trajectory data in the INTERACTION layout, so every later stage reads
// it unchanged (interaction/ngsim_convert.h, interaction/highd_convert.h):
//   <out>/maps/<scenario>.osm, <out>/maps/<scenario>.preprocess.json (every lanelet in group "dense"),
//   <out>/recorded_trackfiles/<scenario>/vehicle_tracks_NNN.csv (+ leads_vehicle_tracks_NNN.csv: the dataset's own
//   preceding vehicle, which aida preprocess compares with its own lead detection), <out>/<scenario>.convert.json.
// Every input is read and checked before anything is written.
#include <fmt/core.h>

#include <filesystem>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_file.h"
#include "interaction/highd_convert.h"
#include "interaction/ngsim_convert.h"
#include "preprocess/recorded_leads.h"

namespace aida::cli {
namespace {

namespace fs = std::filesystem;

struct ConvertArgs {
  std::vector<std::string> inputs;
  std::string out;
};

// Writes one converted scenario (see the file comment) and prints what it holds.
void WriteScenario(const fs::path& out, const interaction::ConvertedScenario& s) {
  interaction::WriteLaneletOsm(out / "maps" / (s.name + ".osm"), s.ways, s.lanelets);
  WriteJsonFile(out / "maps" / (s.name + ".preprocess.json"),
                {{"scenario", s.name}, {"groups", {{"dense", s.lanelet_ids}}}, {"split_group", "dense"}});
  nlohmann::json recordings = nlohmann::json::array();
  for (const interaction::ConvertedRecording& r : s.recordings) {
    const fs::path tracks = out / "recorded_trackfiles" / s.name / (r.name + ".csv");
    interaction::WriteTrackCsv(tracks, r.rows);
    // The dataset's own lead annotation, for aida preprocess's cross-check of the lead detection.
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

int RunConvertNgsim(const ConvertArgs& a) {
  std::vector<interaction::NgsimFile> files;
  for (const std::string& input : a.inputs) files.push_back(interaction::ReadNgsim(input));
  const std::vector<interaction::ConvertedScenario> scenarios = interaction::ConvertNgsim(files);
  fmt::print("aida convert ngsim: {} file(s) -> {} scenario(s) in {}\n", files.size(), scenarios.size(), a.out);
  for (const interaction::ConvertedScenario& s : scenarios) WriteScenario(a.out, s);
  return kExitOk;
}

int RunConvertHighd(const ConvertArgs& a) {
  // Every recording is read and converted before anything is written.
  std::vector<interaction::ConvertedScenario> scenarios;
  for (const std::string& input : a.inputs) scenarios.push_back(interaction::ConvertHighd(interaction::ReadHighd(input)));
  fmt::print("aida convert highd: {} recording(s) -> {} ({} Hz, band-limited resampling)\n", scenarios.size(), a.out,
             interaction::kConvertedRate_hz);
  for (const interaction::ConvertedScenario& s : scenarios) WriteScenario(a.out, s);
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
  CLI::App* highd = cmd->add_subcommand("highd", "highD recordings (NN_tracks.csv with NN_tracksMeta.csv and NN_recordingMeta.csv beside it)");
  highd->add_option("--input", a->inputs, "a recording's NN_tracks.csv (repeatable)")->required()->check(CLI::ExistingFile);
  highd->add_option("--out,-o", a->out, "INTERACTION layout root to write")->required();
  return [a, ngsim, highd] {
    if (ngsim->parsed()) return RunConvertNgsim(*a);
    if (highd->parsed()) return RunConvertHighd(*a);
    return kExitUsage;
  };
}

}  // namespace aida::cli
