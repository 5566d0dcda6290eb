#include "recorder/scenario_spec.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/json_file.h"
#include "core/error.h"

namespace aida::recorder {
namespace {

using nlohmann::json;

class SpecReader {
 public:
  explicit SpecReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& message) const {
    throw InputError({source_, 0, key}, message);
  }
  const json& Require(const json& j, const std::string& key, const std::string& where) const {
    if (!j.is_object() || !j.contains(key)) Fail(where + key, "missing");
    return j.at(key);
  }
  double Number(const json& j, const std::string& key, const std::string& where) const {
    const json& v = Require(j, key, where);
    if (!v.is_number() || !std::isfinite(v.get<double>())) Fail(where + key, "must be a finite number");
    return v.get<double>();
  }
  std::string Text(const json& j, const std::string& key, const std::string& where) const {
    const json& v = Require(j, key, where);
    if (!v.is_string()) Fail(where + key, "must be a string");
    return v.get<std::string>();
  }
  Distribution Dist(const json& j, const std::string& where) const {
    Distribution d;
    if (j.is_number()) {
      d.value = j.get<double>();
      return d;
    }
    if (!j.is_object()) Fail(where, "must be a number or {\"uniform\": [min, max]} or {\"normal\": [mean, sd], \"min\", \"max\"}");
    if (j.contains("uniform")) {
      const json& u = j["uniform"];
      if (!u.is_array() || u.size() != 2 || !(u[0].get<double>() < u[1].get<double>())) Fail(where, "uniform needs [min, max] with min < max");
      d.kind = Distribution::Kind::kUniform;
      d.min = u[0].get<double>();
      d.max = u[1].get<double>();
    } else if (j.contains("normal")) {
      const json& n = j["normal"];
      if (!n.is_array() || n.size() != 2 || !(n[1].get<double>() > 0)) Fail(where, "normal needs [mean, sd] with sd > 0");
      d.kind = Distribution::Kind::kNormal;
      d.mean = n[0].get<double>();
      d.sd = n[1].get<double>();
      if (j.contains("min")) d.min = j["min"].get<double>();
      if (j.contains("max")) d.max = j["max"].get<double>();
      if (!(d.min < d.mean + 3 * d.sd && d.max > d.mean - 3 * d.sd)) Fail(where, "truncation [min, max] leaves almost no mass");
    } else {
      Fail(where, "unknown distribution (use uniform or normal)");
    }
    return d;
  }
  std::map<std::string, Distribution> Attributes(const json& j, const std::string& where) const {
    std::map<std::string, Distribution> out;
    if (!j.is_object()) Fail(where, "must be an object of attribute -> distribution");
    for (const auto& [k, v] : j.items()) out[k] = Dist(v, where + "." + k);
    return out;
  }
  void CheckShares(double total, const std::string& where) const {
    if (std::abs(total - 1.0) > 1e-6) Fail(where, "shares must sum to 1, they sum to " + std::to_string(total));
  }

 private:
  std::string source_;
};

}  // namespace

ScenarioSpec ReadScenarioSpec(const std::filesystem::path& path) {
  const std::string source = path.string();
  SpecReader r(source);
  const nlohmann::json j = ReadJsonFile(path);
  ScenarioSpec s;
  s.directory = path.parent_path();
  try {
    s.name = r.Text(j, "name", "");
    s.net_file = s.directory / r.Text(j, "net", "");
    const json& region = r.Require(j, "region", "");
    s.region = {r.Number(region, "x_min", "region."), r.Number(region, "x_max", "region."),
                r.Number(region, "y_min", "region."), r.Number(region, "y_max", "region.")};
    if (!(s.region.x_min_m < s.region.x_max_m && s.region.y_min_m < s.region.y_max_m)) r.Fail("region", "min must be below max");
    for (const auto& [g, lanes] : r.Require(j, "groups", "").items()) s.groups[g] = lanes.get<std::vector<std::string>>();
    if (j.contains("split_group")) s.split_group = r.Text(j, "split_group", "");
    s.warmup_s = r.Number(j, "warmup_s", "");
    s.recording_s = r.Number(j, "recording_s", "");
    s.recordings = static_cast<int>(r.Number(j, "recordings", ""));
    if (s.warmup_s < 0 || s.recording_s <= 0 || s.recordings < 1) r.Fail("recording_s", "durations must be positive");
    for (const json& f : r.Require(j, "flows", "")) {
      FlowSpec flow;
      flow.id = r.Text(f, "id", "flows.");
      std::istringstream edges(r.Text(f, "edges", "flows." + flow.id + "."));
      for (std::string e; edges >> e;) flow.edges.push_back(e);
      flow.veh_per_h = r.Number(f, "veh_per_h", "flows." + flow.id + ".");
      if (f.contains("period_s")) flow.period_s = r.Number(f, "period_s", "flows." + flow.id + ".");
      if (f.contains("amplitude")) flow.amplitude = r.Number(f, "amplitude", "flows." + flow.id + ".");
      if (f.contains("depart_lane")) flow.depart_lane = r.Text(f, "depart_lane", "flows." + flow.id + ".");
      if (f.contains("depart_speed")) flow.depart_speed = r.Text(f, "depart_speed", "flows." + flow.id + ".");
      if (f.contains("depart_pos")) flow.depart_pos = r.Text(f, "depart_pos", "flows." + flow.id + ".");
      if (flow.veh_per_h < 0 || std::abs(flow.amplitude) >= 1) r.Fail("flows." + flow.id, "needs veh_per_h >= 0 and |amplitude| < 1");
      s.flows.push_back(flow);
    }
    double total = 0;
    for (const json& c : r.Require(j, "vehicle_classes", "")) {
      VehicleClassSpec v;
      v.name = r.Text(c, "name", "vehicle_classes.");
      v.agent_type = r.Text(c, "agent_type", "vehicle_classes." + v.name + ".");
      v.vclass = r.Text(c, "vClass", "vehicle_classes." + v.name + ".");
      v.share = r.Number(c, "share", "vehicle_classes." + v.name + ".");
      v.attributes = r.Attributes(r.Require(c, "attributes", "vehicle_classes." + v.name + "."), "vehicle_classes." + v.name);
      total += v.share;
      s.vehicle_classes.push_back(v);
    }
    r.CheckShares(total, "vehicle_classes");
    total = 0;
    for (const json& d : r.Require(j, "drivers", "")) {
      DriverModelSpec m;
      m.model = r.Text(d, "model", "drivers.");
      m.share = r.Number(d, "share", "drivers." + m.model + ".");
      m.attributes = r.Attributes(r.Require(d, "attributes", "drivers." + m.model + "."), "drivers." + m.model);
      total += m.share;
      s.drivers.push_back(m);
    }
    r.CheckShares(total, "drivers");
    if (j.contains("tracking_noise")) {
      const json& n = j["tracking_noise"];
      s.tracking_noise.sd_m = r.Number(n, "sd_m", "tracking_noise.");
      if (n.contains("correlation_s")) s.tracking_noise.correlation_s = r.Number(n, "correlation_s", "tracking_noise.");
      if (s.tracking_noise.sd_m < 0 || s.tracking_noise.sd_m > 5 || s.tracking_noise.correlation_s < 0) {
        r.Fail("tracking_noise", "needs 0 <= sd_m <= 5 and correlation_s >= 0");
      }
    }
    if (j.contains("sumo_options")) s.sumo_options = j["sumo_options"].get<std::vector<std::string>>();
    if (j.contains("lane_change")) {
      for (const auto& [k, v] : j["lane_change"].items()) s.lane_change[k] = v.is_string() ? v.get<std::string>() : v.dump();
    }
  } catch (const json::exception& e) {
    throw InputError({source, 0, ""}, std::string("invalid scenario: ") + e.what());
  }
  return s;
}

}  // namespace aida::recorder
