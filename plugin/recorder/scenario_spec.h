// A generator scenario: network, recorded region, lane groups, demand and the driver population, read from
// scenarios/<name>/scenario.json (format documented in scenarios/README.md).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "recorder/lanelet_export.h"

namespace aida::recorder {

// A parameter's distribution: a constant, uniform(min, max), or normal(mean, sd) truncated to [min, max]
// by rejection.
struct Distribution {
  enum class Kind { kConstant, kUniform, kNormal } kind = Kind::kConstant;
  double value = 0, mean = 0, sd = 0, min = -1e300, max = 1e300;
};

struct VehicleClassSpec {
  std::string name, agent_type, vclass;
  double share = 0;
  std::map<std::string, Distribution> attributes;  // vType attributes: length, width, maxSpeed, ...
};

struct DriverModelSpec {
  std::string model;  // SUMO carFollowModel: EIDM, IDM, Krauss, ...
  double share = 0;
  std::map<std::string, Distribution> attributes;  // vType attributes of the model
};

struct FlowSpec {
  std::string id;
  std::vector<std::string> edges;
  double veh_per_h = 0;
  double period_s = 0, amplitude = 0;  // rate(t) = veh_per_h * demand * (1 + amplitude sin(2 pi t / period))
  // SUMO's departLane, departSpeed and departPos; departPos "last" inserts behind the last vehicle, which
  // keeps a single-lane entry from capping the inflow below the demand.
  std::string depart_lane = "random", depart_speed = "max", depart_pos = "base";
};

// Tracking noise of the recorded positions (recorder/region_recorder.h); sd 0: exact positions.
struct TrackingNoise {
  double sd_m = 0;           // stationary sd of x and y
  double correlation_s = 0;  // AR(1) correlation time; 0: white
};

struct ScenarioSpec {
  std::filesystem::path directory;  // of scenario.json; relative paths resolve against it
  std::string name;                 // scenario name in the INTERACTION layout
  std::filesystem::path net_file;
  RegionBox region;
  std::map<std::string, std::vector<std::string>> groups;  // lane group -> SUMO lane ids
  std::string split_group = "dense";
  double warmup_s = 0, recording_s = 0;
  int recordings = 1;
  std::vector<FlowSpec> flows;
  std::vector<VehicleClassSpec> vehicle_classes;
  std::vector<DriverModelSpec> drivers;
  std::map<std::string, std::string> lane_change;  // laneChangeModel attributes shared by all drivers
  std::vector<std::string> sumo_options;           // extra SUMO options of the scenario (after the pinned ones)
  TrackingNoise tracking_noise;                    // "tracking_noise": {"sd_m": .., "correlation_s": ..}
};

// Reads and validates (known keys, positive durations, shares summing to 1, well-formed distributions);
// throws InputError naming the file and key.
ScenarioSpec ReadScenarioSpec(const std::filesystem::path& path);

}  // namespace aida::recorder
