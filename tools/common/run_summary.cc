#include "common/run_summary.h"

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/json_file.h"

namespace aida::cli {

namespace {

double Value(const nlohmann::json& j, const std::string& key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

// j[key], or null when j has no such member (operator[] on a const json must not be given a missing key).
const nlohmann::json& Member(const nlohmann::json& j, const std::string& key) {
  static const nlohmann::json null;
  return j.is_object() && j.contains(key) ? j[key] : null;
}

RunSummary SummaryOf(const nlohmann::json& s) {
  RunSummary r;
  const nlohmann::json& c = s.at("contacts");
  r.contacts = Value(s, "collisions");
  r.primary = Value(c, "primary");
  r.secondary = Value(c, "secondary");
  r.cut_in = Value(c, "cut_in");
  r.sumo = Value(c, "sumo");
  r.per_mvkm = Value(Member(c, "per_million_vehicle_km"), "all");
  r.per_mvkm_primary = Value(Member(c, "per_million_vehicle_km"), "primary");
  long steps = 0, interventions = 0;
  for (const auto& [model, e] : s.at("envelope").at("by_model").items()) {
    steps += e.at("agent_steps").get<long>();
    interventions += e.at("interventions").get<long>();
    for (const auto& [type_id, t] : Member(e, "by_vtype").items()) {
      r.envelope_by_vtype[type_id] += {t.at("agent_steps").get<long>(), t.at("interventions").get<long>()};
    }
  }
  r.intervention_rate = steps > 0 ? static_cast<double>(interventions) / static_cast<double>(steps) : 0.0;
  const nlohmann::json& free_road = s.at("free_road");
  r.free_road = free_road.at("driver").get<std::string>();
  r.code_version = s.at("code_version").get<std::string>();
  long free_road_steps = 0;
  for (const auto& [model, e] : free_road.at("by_model").items()) free_road_steps += e.at("free_road_steps").get<long>();
  r.free_road_share = steps > 0 ? static_cast<double>(free_road_steps) / static_cast<double>(steps) : 0.0;
  r.throughput = Value(s, "throughput_veh_per_h");
  r.speed = Value(Member(Member(s, "speed_mps"), "all"), "mean");
  const nlohmann::json& headways = Member(s, "time_headway_s");
  r.headway_p10 = Value(Member(headways, "controlled"), "p10");
  r.headway_p50 = Value(Member(headways, "controlled"), "p50");
  r.headway_p90 = Value(Member(headways, "controlled"), "p90");
  r.sumo_headway_p50 = Value(Member(headways, "sumo"), "p50");
  r.bounded = Value(s, "bounded_share");
  const nlohmann::json& audit = Member(s.at("envelope"), "audit");
  const auto share = [](const nlohmann::json& tally) { return Value(tally, "vehicle_steps") > 0 ? Value(tally, "share") : std::nan(""); };
  r.above_envelope_model = share(Member(audit, "controlled"));
  r.above_envelope_sumo = share(Member(audit, "sumo"));
  double following = 0, outside = 0;
  const nlohmann::json& training_support = Member(s, "training_support");
  if (training_support.is_object()) r.outside_support_driver = training_support.value("driver", std::string("model"));
  const nlohmann::json& support = Member(training_support, "by_model");
  if (support.is_object()) {
    for (const auto& [model, t] : support.items()) {
      if (!t.value("recorded", false)) continue;
      following += Value(t, "car_following_steps");
      outside += Value(t, "outside_steps");
    }
  }
  r.outside_support_share = following > 0 ? outside / following : std::nan("");
  return r;
}

}  // namespace

RunSummary ReadRunSummary(const std::filesystem::path& summary_path) {
  RunSummary r;
  try {
    r = SummaryOf(ReadJsonFile(summary_path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError({summary_path.string(), 0, "contacts/envelope"}, std::string("not a summary of this aida-sumo run: ") + e.what());
  }
  if (std::isnan(r.contacts) || std::isnan(r.throughput)) {
    throw InputError({summary_path.string(), 0, "collisions/throughput_veh_per_h"}, "not a summary of this aida-sumo run");
  }
  return r;
}

}  // namespace aida::cli
