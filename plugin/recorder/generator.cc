#include "recorder/generator.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "core/json_file.h"
#include "core/progress.h"
#include "interaction/interaction_writer.h"
#include "recorder/driver_population.h"
#include "recorder/lanelet_export.h"
#include "recorder/region_recorder.h"
#include "sumo/sumo_session.h"

namespace aida::recorder {
namespace {

namespace fs = std::filesystem;

nlohmann::json DriversSidecar(const RegionRecorder& recorder, const std::map<std::string, const Driver*>& by_vehicle) {
  nlohmann::json tracks = nlohmann::json::array();
  for (const TrackIdentity& t : recorder.tracks()) {
    nlohmann::json j = {{"track_id", t.track_id}, {"sumo_id", t.sumo_id}, {"first_frame", t.first_frame},
                        {"last_frame", t.last_frame}};
    const auto it = by_vehicle.find(t.sumo_id);
    if (it != by_vehicle.end()) {
      const Driver& d = *it->second;
      j["car_follow_model"] = d.model;
      j["vehicle_class"] = d.vehicle_class;
      j["flow"] = d.flow_id;
      j["depart_s"] = d.depart_s;
      j["parameters"] = d.attributes;
    }
    tracks.push_back(j);
  }
  return {{"format", "aida-drivers"}, {"format_version", 1}, {"tracks", tracks}};
}

void WriteGroups(const fs::path& path, const ScenarioSpec& spec, const LaneletExport& lanelets) {
  nlohmann::json groups = nlohmann::json::object();
  for (const auto& [g, ids] : lanelets.groups) groups[g] = ids;
  nlohmann::json lanes = nlohmann::json::object();
  for (const auto& [lane, id] : lanelets.lanelet_of_lane) lanes[std::to_string(id)] = lane;
  const nlohmann::json j = {{"scenario", spec.name},
                            {"groups", groups},
                            {"split_group", spec.split_group},
                            {"comment", nlohmann::json{{"lanelet_to_sumo_lane", lanes}}}};
  WriteJsonFile(path, j);
}

}  // namespace

GenerateResult Generate(const ScenarioSpec& spec, const GenerateOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  const double end_s = spec.warmup_s + spec.recordings * spec.recording_s;
  const std::vector<Driver> drivers = SampleDrivers(spec, end_s, options.demand, options.seed);
  std::map<std::string, const Driver*> by_vehicle;
  std::map<std::string, std::string> agent_type_of_vtype;
  for (const Driver& d : drivers) {
    by_vehicle[d.vehicle_id] = &d;
    agent_type_of_vtype[d.type_id] = d.agent_type;
  }
  const fs::path route_file = options.out_dir / "sumo" / (spec.name + ".rou.xml");
  WriteRouteFile(route_file, spec, drivers);

  std::vector<std::string> args = sumo::PinnedSumoOptions(static_cast<int>(options.seed % 2147483647));
  for (const std::string& a : {std::string("--net-file"), spec.net_file.string(), std::string("--route-files"),
                               route_file.string(), std::string("--begin"), std::string("0"), std::string("--end"),
                               std::to_string(end_s)}) {
    args.push_back(a);
  }
  args.insert(args.end(), spec.sumo_options.begin(), spec.sumo_options.end());
  sumo::SumoSession session(args);

  GenerateResult result;
  nlohmann::json recordings = nlohmann::json::array();
  const fs::path track_dir = options.out_dir / "recorded_trackfiles" / spec.name;
  if (options.record) {
    std::vector<sumo::LaneGeometry> lanes;
    for (const std::string& id : session.LaneIds()) lanes.push_back(session.Lane(id));
    const LaneletExport lanelets = ExportLanelets(lanes, spec.region, spec.groups);
    interaction::WriteLaneletOsm(options.out_dir / "maps" / (spec.name + ".osm"), lanelets.ways, lanelets.lanelets);
    WriteGroups(options.out_dir / "maps" / (spec.name + ".preprocess.json"), spec, lanelets);
  }

  RegionRecorder recorder(spec.region, options.noise, options.seed ^ 0x9e3779b97f4a7c15ULL);
  recorder.SetAgentTypes(agent_type_of_vtype);
  const long total_steps = std::lround(end_s * 10.0);
  const long warmup_steps = std::lround(spec.warmup_s * 10.0);
  const long steps_per_recording = std::lround(spec.recording_s * 10.0);
  Progress progress("generate", total_steps / 10, "simulated s", options.progress);
  std::vector<sumo::VehicleSnapshot> vehicles;
  for (long step = 0; step < total_steps; ++step) {
    session.Step();
    if (step >= warmup_steps && options.record) {
      const long in_window = (step - warmup_steps) % steps_per_recording;
      if (in_window == 0) recorder.BeginRecording();
      session.Vehicles(vehicles);
      result.vehicle_steps += static_cast<long>(vehicles.size());
      recorder.AddFrame(vehicles);
      if (in_window == steps_per_recording - 1) {
        const int index = static_cast<int>((step - warmup_steps) / steps_per_recording);
        char tracks_name[32], drivers_name[32];
        std::snprintf(tracks_name, sizeof tracks_name, "vehicle_tracks_%03d.csv", index);
        std::snprintf(drivers_name, sizeof drivers_name, "drivers_%03d.json", index);
        const std::vector<interaction::TrackRow> rows = recorder.Rows();
        interaction::WriteTrackCsv(track_dir / tracks_name, rows);
        const nlohmann::json sidecar = DriversSidecar(recorder, by_vehicle);
        WriteJsonFile(track_dir / drivers_name, sidecar, 1);
        result.rows_recorded += static_cast<long>(rows.size());
        result.tracks_recorded += static_cast<long>(recorder.tracks().size());
        recordings.push_back({{"file", (track_dir / tracks_name).string()}, {"rows", rows.size()},
                              {"tracks", recorder.tracks().size()}});
      }
    } else {
      result.vehicle_steps += session.VehicleCount();
    }
    if (step % 10 == 0) progress.Update(step / 10);
  }
  progress.Finish();
  result.vehicles_inserted = static_cast<long>(drivers.size());
  result.collisions = session.num_collisions();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.summary = {{"scenario", spec.name},
                    {"seed", options.seed},
                    {"demand", options.demand},
                    {"tracking_noise", {{"sd_m", options.noise.sd_m}, {"correlation_s", options.noise.correlation_s}}},
                    {"simulated_s", end_s},
                    {"vehicles_in_demand", result.vehicles_inserted},
                    {"vehicle_steps", result.vehicle_steps},
                    {"rows_recorded", result.rows_recorded},
                    {"tracks_recorded", result.tracks_recorded},
                    {"collisions", result.collisions},
                    {"wall_s", result.wall_s},
                    {"vehicle_steps_per_s", result.vehicle_steps / std::max(1e-9, result.wall_s)},
                    {"recordings", recordings}};
  return result;
}

}  // namespace aida::recorder
