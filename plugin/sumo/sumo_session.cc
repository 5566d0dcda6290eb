#include "sumo/sumo_session.h"

// libsumo declares its GUI functions only for builds with the GUI; Debian's libsumocpp is one (it links FOX
// and exports libsumo::GUI::screenshot and trackVehicle).
#ifndef HAVE_LIBSUMOGUI
#define HAVE_LIBSUMOGUI 1
#endif
#include <libsumo/libsumo.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "core/error.h"
#include "sumo/gui_event_loop.h"
#include "sumo/select_waker.h"

namespace aida::sumo {
namespace {

// libsumo reports every problem as an exception; turn them into our error type at this edge, naming the
// call (the field) and, for a vehicle's call, the vehicle.
template <typename F>
auto Guard(const char* what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const libsumo::TraCIException& e) {
    throw InputError({"sumo", 0, what}, e.what());
  } catch (const std::exception& e) {
    throw InputError({"sumo", 0, what}, e.what());
  }
}

template <typename F>
auto GuardVehicle(const char* call, const std::string& vehicle, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const libsumo::TraCIException& e) {
    throw InputError({"sumo", 0, call}, "vehicle '" + vehicle + "': " + e.what());
  } catch (const std::exception& e) {
    throw InputError({"sumo", 0, call}, "vehicle '" + vehicle + "': " + e.what());
  }
}

// A lateral offset beyond this (m) is a lane change in progress (without the sublane model a vehicle
// otherwise drives on its lane's centre line).
constexpr double kStraddling_m = 1e-3;
// Yielding at a merge: a car due at the merge point less than this after the yielding car has crossed it
// (and its length more) goes first; the other's arrival time takes a speed of at least kCreep_mps.
constexpr double kYieldHeadway_s = 1.0;
constexpr double kCreep_mps = 0.1;

// Time to cover `distance_m` from `speed_mps` at a constant `accel_mps2` > 0: the root of
// d = v t + a t^2 / 2. A yielding car crosses the merge accelerating, as SUMO's drivers' arrival and leave
// times assume (MSLink); at its present speed instead, a car standing at its stop line (0.1 m/s creep)
// needed 77 s to clear 7.6 m and yielded to every car within 77 s of the merge. Measured on the merging
// scenario (edited AIDA, seed 1): the westbound lane drop then passed 1043 veh/h against 1408 without model
// cars, with a queue of model and SUMO cars 1.2 km long behind it.
double TimeToCover(double distance_m, double speed_mps, double accel_mps2) {
  if (!(accel_mps2 > 0)) return distance_m / std::max(speed_mps, kCreep_mps);  // a vType that cannot accelerate
  return (std::sqrt(speed_mps * speed_mps + 2.0 * accel_mps2 * distance_m) - speed_mps) / accel_mps2;
}

}  // namespace

std::vector<std::string> PinnedSumoOptions(int seed) {
  return {"--step-length", "0.1", "--step-method.ballistic", "false",
          "--collision.action", "warn", "--collision.mingap-factor", "0", "--time-to-teleport", "-1",
          "--seed", std::to_string(seed), "--no-step-log", "true", "--duration-log.disable", "true",
          "--no-warnings", "true", "--xml-validation", "never"};
}

double VehicleSnapshot::yaw_rad() const { return (90.0 - angle_deg) * M_PI / 180.0; }

geometry::Point VehicleSnapshot::centre_m() const {
  const double yaw = yaw_rad();
  return front_m - 0.5 * length_m * geometry::Point(std::cos(yaw), std::sin(yaw));
}

namespace {
constexpr const char* kGuiWindowSize = "1280,960";  // also the screenshots' size
}  // namespace

SumoSession::SumoSession(const std::vector<std::string>& arguments, bool gui) {
  // SUMO looks up its data (e.g. XML schemas) under SUMO_HOME; Debian installs it in /usr/share/sumo.
  ::setenv("SUMO_HOME", "/usr/share/sumo", /*overwrite=*/0);
  if (gui) {
    std::vector<std::string> command = {"sumo-gui"};
    command.insert(command.end(), arguments.begin(), arguments.end());
    command.insert(command.end(), {"--start", "--quit-on-end"});
    // SUMO 1.15's GUI start copies the command into an argv of exactly command.size() pointers, and FOX
    // writes the terminating NULL one past its end: with an odd count that lands on the next heap chunk's
    // header ("corrupted size vs. prev_size" later, measured). An even count leaves that word inside
    // malloc's 16-byte rounding, so the window size is given as one token or two to make the count even.
    if (command.size() % 2 == 1) {
      command.push_back("--window-size=" + std::string(kGuiWindowSize));
    } else {
      command.insert(command.end(), {"--window-size", kGuiWindowSize});
    }
    const std::vector<pid_t> before = ThreadIds();
    Guard("start sumo-gui", [&] {
      libsumo::Simulation::start(command);
      return 0;
    });
    gui_threads_ = NewThreads(before, ThreadIds());
    return;
  }
  Guard("start", [&] {
    libsumo::Simulation::load(arguments);
    return 0;
  });
}

SumoSession::~SumoSession() {
  // sumo-gui's close can wait forever on a GUI thread blocked in a new event loop (select_waker.h). While
  // it runs, a GUI thread found blocked in select() has its loop stopped again and is woken.
  std::optional<SelectWaker> wake_gui;
  if (!gui_threads_.empty()) {
    wake_gui.emplace(gui_threads_, std::chrono::milliseconds(20), std::chrono::milliseconds(20), StopGuiEventLoop);
  }
  try {
    libsumo::Simulation::close();
  } catch (...) {
    // Closing must not throw from a destructor; SUMO has already reported the problem.
  }
}

void SumoSession::Step() { traffic_.Advance(); }

double SumoSession::time_s() const { return libsumo::Simulation::getTime(); }

int SumoSession::min_expected_vehicles() const { return libsumo::Simulation::getMinExpectedNumber(); }

std::vector<std::string> SumoSession::VehicleIds() const {
  return Guard("vehicle ids", [] { return libsumo::Vehicle::getIDList(); });
}

long SumoSession::VehicleCount() const { return libsumo::Vehicle::getIDCount(); }

VehicleSnapshot SumoSession::Vehicle(const std::string& id) const {
  return Guard("vehicle", [&] {
    VehicleSnapshot v;
    v.id = id;
    v.type_id = libsumo::Vehicle::getTypeID(id);
    v.lane_id = libsumo::Vehicle::getLaneID(id);
    const libsumo::TraCIPosition p = libsumo::Vehicle::getPosition(id);
    v.front_m = geometry::Point(p.x, p.y);
    v.angle_deg = libsumo::Vehicle::getAngle(id);
    v.speed_mps = libsumo::Vehicle::getSpeed(id);
    v.length_m = libsumo::Vehicle::getLength(id);
    v.width_m = libsumo::Vehicle::getWidth(id);
    return v;
  });
}

void SumoSession::Vehicles(std::vector<VehicleSnapshot>& out) const {
  const std::vector<std::string> ids = VehicleIds();
  out.resize(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) out[i] = Vehicle(ids[i]);
}

std::vector<std::string> SumoSession::LaneIds() const {
  return Guard("lane ids", [] { return libsumo::Lane::getIDList(); });
}

LaneGeometry SumoSession::Lane(const std::string& id) const {
  return Guard("lane", [&] {
    LaneGeometry g;
    g.id = id;
    g.edge_id = libsumo::Lane::getEdgeID(id);
    g.width_m = libsumo::Lane::getWidth(id);
    g.length_m = libsumo::Lane::getLength(id);
    for (const auto& p : libsumo::Lane::getShape(id).value) g.shape_m.emplace_back(p.x, p.y);
    for (const auto& link : libsumo::Lane::getLinks(id)) {
      g.successors.push_back(link.approachedInternal.empty() ? link.approachedLane : link.approachedInternal);
    }
    return g;
  });
}

long SumoSession::ArrivedCount() const { return libsumo::Simulation::getArrivedNumber(); }

double SumoSession::LanePosition(const std::string& vehicle) const {
  return GuardVehicle("Vehicle::getLanePosition", vehicle, [&] { return libsumo::Vehicle::getLanePosition(vehicle); });
}

geometry::Point SumoSession::FrontPosition(const std::string& vehicle) const {
  return GuardVehicle("Vehicle::getPosition", vehicle, [&] {
    const libsumo::TraCIPosition p = libsumo::Vehicle::getPosition(vehicle);
    return geometry::Point(p.x, p.y);
  });
}

void SumoSession::Remove(const std::string& vehicle) {
  GuardVehicle("Vehicle::remove", vehicle, [&] {
    libsumo::Vehicle::remove(vehicle);
    return 0;
  });
}

void SumoSession::SetColor(const std::string& vehicle, int r, int g, int b) {
  GuardVehicle("Vehicle::setColor", vehicle, [&] {
    libsumo::Vehicle::setColor(vehicle, libsumo::TraCIColor(r, g, b, 255));
    return 0;
  });
}

void SumoSession::SetParameter(const std::string& vehicle, const std::string& key, const std::string& value) {
  GuardVehicle("Vehicle::setParameter", vehicle, [&] {
    libsumo::Vehicle::setParameter(vehicle, key, value);
    return 0;
  });
}

namespace {
constexpr const char* kGuiView = "View #0";  // sumo-gui's first (only) view
}  // namespace

void SumoSession::SetGuiZoom(double percent) {
  Guard("GUI::setZoom", [&] {
    libsumo::GUI::setZoom(kGuiView, percent);
    return 0;
  });
}

void SumoSession::TrackInGui(const std::string& vehicle) {
  GuardVehicle("GUI::trackVehicle", vehicle, [&] {
    libsumo::GUI::trackVehicle(kGuiView, vehicle);
    return 0;
  });
}

void SumoSession::Screenshot(const std::string& file) {
  Guard("GUI::screenshot", [&] {
    libsumo::GUI::screenshot(kGuiView, file);
    return 0;
  });
}

double LibsumoTraffic::time_s() const { return libsumo::Simulation::getTime(); }

double LibsumoTraffic::step_length_s() const { return libsumo::Simulation::getDeltaT(); }

std::vector<std::string> LibsumoTraffic::TypeIds() const {
  return Guard("VehicleType::getIDList", [] { return libsumo::VehicleType::getIDList(); });
}

std::string LibsumoTraffic::TypeParameter(const std::string& type_id, const std::string& key) const {
  return Guard("VehicleType::getParameter", [&] { return libsumo::VehicleType::getParameter(type_id, key); });
}

std::vector<std::string> LibsumoTraffic::VehicleIds() const {
  return Guard("Vehicle::getIDList", [] { return libsumo::Vehicle::getIDList(); });
}

std::string LibsumoTraffic::TypeOf(const std::string& vehicle) const {
  return GuardVehicle("Vehicle::getTypeID", vehicle, [&] { return libsumo::Vehicle::getTypeID(vehicle); });
}

VehicleLimits LibsumoTraffic::Limits(const std::string& vehicle) const {
  return GuardVehicle("vehicle limits", vehicle, [&] {
    VehicleLimits l;
    l.type_id = libsumo::Vehicle::getTypeID(vehicle);
    l.vehicle_class = libsumo::Vehicle::getVehicleClass(vehicle);
    l.min_gap_m = libsumo::Vehicle::getMinGap(vehicle);
    l.accel_mps2 = libsumo::Vehicle::getAccel(vehicle);
    l.decel_mps2 = libsumo::Vehicle::getDecel(vehicle);
    l.emergency_decel_mps2 = libsumo::Vehicle::getEmergencyDecel(vehicle);
    l.tau_s = libsumo::Vehicle::getTau(vehicle);
    return l;
  });
}

std::optional<double> LibsumoTraffic::Speed(const std::string& vehicle) const {
  try {
    return libsumo::Vehicle::getSpeed(vehicle);
  } catch (const libsumo::TraCIException&) {
    return std::nullopt;  // not known to SUMO (any more)
  }
}

// getLeader sees only the lanes of the vehicle's own route. SUMO's drivers also keep their distance to
// vehicles it does not report, and a model-driven car (speed mode 0: no SUMO safety, no right of way) must
// see them as well, or it drives into them (measured on the merging scenario: every contact left under the
// envelope was one of these):
// - a car on the lane a lane change is moving it onto (with lanechange.duration the change takes seconds,
//   and getLeader switches to the target lane's leader only halfway, often inside its minGap);
// - a car ahead whose lane change is moving it onto this car's lane (the same halfway switch);
// - at a merge (a lane drop), the car on a merging lane that reaches the merge point first; it is read as a
//   leader at the gap the two will have once merged (negative while side by side). A car with the right of
//   way, or already in the junction, follows only those that can no longer stop before their stop line (a
//   car waiting there would otherwise wait for it in turn). A car that must yield and can still stop
//   follows the stop line at its lane's end, standing, while a car with the right of way is due at the
//   merge before it could cross it.
LeaderReading LibsumoTraffic::Leader(const std::string& vehicle, double range_m) const {
  return Leader(vehicle, range_m, GuardVehicle("Vehicle::getMinGap", vehicle, [&] { return libsumo::Vehicle::getMinGap(vehicle); }));
}

// The controller passes the minGap it read at attach. It was kept in a hash map by vehicle id, whose lookup
// was the controller's largest self time in `aida-sumo bench` (perf; its nodes are out of cache after
// SUMO's step).
LeaderReading LibsumoTraffic::Leader(const std::string& vehicle, double range_m, double min_gap_m) const {
  return GuardVehicle("Vehicle::getLeader", vehicle, [&] {
    // Each reading only where the simulation can have it (two libsumo lookups per vehicle-step otherwise).
    const NetworkFeatures& features = Features();
    merge_leaders_.clear();
    if (features.yield_merges) {
      const std::string lane = libsumo::Vehicle::getLaneID(vehicle);
      if (!lane.empty()) AddMergeLeaders(vehicle, lane, range_m, merge_leaders_);
    }
    // getLeader sees a car on the foe's internal lane too, once it is in the junction, and alongside at a gap
    // that is no distance along either lane (LaneDrop.ACarInTheJunctionAlongsideIsALeaderInMergeOrder): its
    // reading in merge order, along the merged lane, takes the place of getLeader's.
    LeaderReading nearest = RouteLeader(vehicle, range_m, min_gap_m);
    if (std::any_of(merge_leaders_.begin(), merge_leaders_.end(), [&](const LeaderReading& r) { return !r.stop_line && r.id == nearest.id; })) {
      nearest = LeaderReading{};
    }
    // Of two leaders the one that asks for the lower speed now (BindingSpeedSquared, with the car's own
    // decel). The nearer is not always it: a stop line 24 m ahead binds before a car 2 m ahead at 10 m/s
    // only once the car is about 10 m from the line. Measured (BC-MLP, envelope, seed 8, t = 730-737 s)
    // before a car in merge order bound at its merge point: a car crawling 0.2-0.8 m behind another read a
    // merging car at -1.8 m for 7 s instead, and ran into the one ahead.
    // Read only when there are two to compare, each once.
    double decel_mps2 = -1;
    std::optional<double> nearest_sq;
    const auto safe_speed_sq = [&](const LeaderReading& r) {
      return BindingSpeedSquared(r, BindsStanding(r) ? 0.0 : libsumo::Vehicle::getSpeed(r.id), decel_mps2);
    };
    const auto consider = [&](const LeaderReading& r) {
      if (r.id.empty() || r.gap_m > range_m) return;
      if (nearest.id.empty()) {
        nearest = r;
        return;
      }
      if (decel_mps2 < 0) decel_mps2 = libsumo::Vehicle::getDecel(vehicle);
      if (!nearest_sq) nearest_sq = safe_speed_sq(nearest);
      if (const double r_sq = safe_speed_sq(r); r_sq < *nearest_sq) {
        nearest = r;
        nearest_sq = r_sq;
      }
    };
    if (features.lane_changes_take_time) {
      const std::vector<Straddler>& straddlers = Straddlers();
      for (const Straddler& s : straddlers) {
        if (s.id == vehicle) consider(StraddledLaneLeader(s));
      }
      consider(ChangerIntoLaneLeader(vehicle, straddlers));
    }
    for (const LeaderReading& r : merge_leaders_) consider(r);
    return nearest;
  });
}

LeaderReading LibsumoTraffic::StraddledLaneLeader(const Straddler& self) const {
  // The vehicles on the lane beside that the car covers. getNeighbors would be the call, but measured
  // (1.15), it reports nothing once the change has started. Positions along lanes of one edge are compared
  // directly.
  LeaderReading nearest;
  for (const std::string& id : libsumo::Lane::getLastStepVehicleIDs(self.other_lane)) {
    if (id == self.id) continue;
    const double front_m = libsumo::Vehicle::getLanePosition(id);
    if (front_m <= self.front_m) continue;  // not ahead
    const double gap_m = front_m - libsumo::Vehicle::getLength(id) - self.front_m;
    if (nearest.id.empty() || gap_m < nearest.gap_m) nearest = {id, gap_m};
  }
  return nearest;
}

const std::vector<LibsumoTraffic::Straddler>& LibsumoTraffic::Straddlers() const {
  const double now_s = libsumo::Simulation::getTime();
  if (now_s == straddlers_time_s_) return straddlers_;
  straddlers_time_s_ = now_s;
  straddlers_.clear();
  // A vehicle with a lateral offset on its lane also covers the lane on that side: the target lane before
  // halfway, the lane it leaves after (lane ids "<edge>_<index>", index 0 the rightmost; positive is left).
  for (const std::string& id : libsumo::Vehicle::getIDList()) {
    const double lateral_m = libsumo::Vehicle::getLateralLanePosition(id);
    if (std::abs(lateral_m) <= kStraddling_m) continue;
    const int index = libsumo::Vehicle::getLaneIndex(id) + (lateral_m > 0 ? 1 : -1);
    if (index < 0) continue;
    straddlers_.push_back({id, libsumo::Vehicle::getRoadID(id) + "_" + std::to_string(index), libsumo::Vehicle::getLanePosition(id),
                           libsumo::Vehicle::getLength(id)});
  }
  return straddlers_;
}

// Measured on the merging scenario (edited AIDA, seed 2, t = 894-895.5): a SUMO car 9 m ahead on the lane
// beside changed onto a model car's lane in a queue. The model car, seeing no leader, drove by the free-road
// law (+1.5 m/s^2) for 1.5 s and first read the car, past halfway, at a gap of -0.47 m.
LeaderReading LibsumoTraffic::ChangerIntoLaneLeader(const std::string& vehicle, const std::vector<Straddler>& straddlers) const {
  if (straddlers.empty()) return {};
  const std::string lane = libsumo::Vehicle::getLaneID(vehicle);
  const double position_m = libsumo::Vehicle::getLanePosition(vehicle);
  LeaderReading nearest;
  for (const Straddler& s : straddlers) {
    if (s.other_lane != lane || s.id == vehicle || s.front_m <= position_m) continue;
    const double gap_m = s.front_m - s.length_m - position_m;
    if (nearest.id.empty() || gap_m < nearest.gap_m) nearest = {s.id, gap_m};
  }
  return nearest;
}

namespace {
double NumericOption(const char* name) {
  try {
    return std::stod(libsumo::Simulation::getOption(name));
  } catch (const std::exception&) {
    return 0;  // not an option of this SUMO, or not numeric: the feature is taken as absent
  }
}
}  // namespace

const LibsumoTraffic::NetworkFeatures& LibsumoTraffic::Features() const {
  if (features_) return *features_;
  // Continuous lane changes (lanechange.duration > 0) or the sublane model put vehicles off their lane's
  // centre line; otherwise a lane change is instantaneous and no vehicle straddles two lanes.
  NetworkFeatures f;
  f.lane_changes_take_time = NumericOption("lanechange.duration") > 0 || NumericOption("lateral-resolution") > 0;
  for (const std::string& from : libsumo::Lane::getIDList()) {
    if (from.empty() || from[0] == ':') continue;
    for (const libsumo::TraCIConnection& link : libsumo::Lane::getLinks(from)) {
      incoming_[link.approachedLane].push_back({from, link.approachedInternal, link.hasPrio});
    }
  }
  for (const auto& [to, links] : incoming_) {
    f.yield_merges = f.yield_merges || (links.size() > 1 && std::any_of(links.begin(), links.end(), [](const Incoming& in) { return !in.has_priority; }));
  }
  features_ = f;
  return *features_;
}

const std::vector<LibsumoTraffic::Merge>& LibsumoTraffic::MergesOf(const std::string& lane) const {
  if (const auto it = merges_.find(lane); it != merges_.end()) return it->second;
  const auto approach = [](const std::string& from, const std::string& via, bool has_priority) {
    const double via_m = via.empty() ? 0.0 : libsumo::Lane::getLength(via);
    return MergeApproach{from, libsumo::Lane::getLength(from) + via_m, via_m, has_priority};
  };
  const bool internal = !lane.empty() && lane[0] == ':';
  std::vector<Merge> merges;
  for (const libsumo::TraCIConnection& link : libsumo::Lane::getLinks(lane)) {
    // In the junction the stop line is behind: the car goes on, as one with the right of way.
    Merge merge{libsumo::Lane::getEdgeID(link.approachedLane),
                internal ? MergeApproach{lane, libsumo::Lane::getLength(lane), -1, true} : approach(lane, link.approachedInternal, link.hasPrio),
                {}};
    for (const Incoming& in : incoming_[link.approachedLane]) {
      if (in.from == lane || in.via == lane) continue;
      merge.foes.push_back(approach(in.from, in.via, in.has_priority));
      if (!in.via.empty()) merge.foes.push_back({in.via, libsumo::Lane::getLength(in.via), -1, true});
    }
    if (!merge.foes.empty()) merges.push_back(std::move(merge));
  }
  return merges_.emplace(lane, std::move(merges)).first->second;
}

void LibsumoTraffic::AddMergeLeaders(const std::string& vehicle, const std::string& lane, double range_m, std::vector<LeaderReading>& out) const {
  const std::vector<Merge>& merges = MergesOf(lane);
  if (merges.empty()) return;
  const Merge* merge = &merges.front();
  if (merges.size() > 1) {  // the lane branches: the merge on the route
    const std::vector<std::string> route = libsumo::Vehicle::getRoute(vehicle);
    const std::size_t next = static_cast<std::size_t>(libsumo::Vehicle::getRouteIndex(vehicle)) + 1;
    if (next >= route.size()) return;
    const auto it = std::find_if(merges.begin(), merges.end(), [&](const Merge& m) { return m.merged_edge == route[next]; });
    if (it == merges.end()) return;
    merge = &*it;
  }
  const double ego_to_merge_m = merge->own.to_merge_m - libsumo::Vehicle::getLanePosition(vehicle);
  if (ego_to_merge_m > range_m) return;
  // Can a car still stop before its stop line at its decel? One that cannot goes on (as SUMO's drivers do
  // once committed), and one that can and has no right of way yields.
  const auto can_stop = [](const std::string& id, double v_mps, double to_stop_line_m) {
    return to_stop_line_m >= 0 && v_mps * v_mps <= 2.0 * libsumo::Vehicle::getDecel(id) * to_stop_line_m;
  };
  const double ego_to_stop_line_m = ego_to_merge_m - merge->own.stop_line_m;
  const double ego_mps = merge->own.has_priority ? 0.0 : libsumo::Vehicle::getSpeed(vehicle);
  const bool yields = !merge->own.has_priority && can_stop(vehicle, ego_mps, ego_to_stop_line_m);
  // A yielding car lets a car with the right of way go first when that one is due at the merge (at its
  // present speed) before this one has crossed it (accelerating at its vType's accel) and a headway more.
  const double clears_s =
      yields ? TimeToCover(ego_to_merge_m + libsumo::Vehicle::getLength(vehicle), ego_mps, libsumo::Vehicle::getAccel(vehicle)) + kYieldHeadway_s : 0.0;
  for (const MergeApproach& foe : merge->foes) {
    for (const std::string& id : libsumo::Lane::getLastStepVehicleIDs(foe.lane)) {
      const double foe_to_merge_m = foe.to_merge_m - libsumo::Vehicle::getLanePosition(id);
      if (foe_to_merge_m < ego_to_merge_m) {  // it merges first
        // A car with the right of way (or committed) does not wait for one that can still yield.
        if (!yields && !foe.has_priority && can_stop(id, libsumo::Vehicle::getSpeed(id), foe_to_merge_m - foe.stop_line_m)) continue;
        out.push_back({id, ego_to_merge_m - foe_to_merge_m - libsumo::Vehicle::getLength(id), false, ego_to_merge_m});
      } else if (yields && foe.has_priority && foe_to_merge_m / std::max(libsumo::Vehicle::getSpeed(id), kCreep_mps) < clears_s) {
        out.push_back({id, ego_to_stop_line_m, true});
      }
    }
  }
}

LeaderReading LibsumoTraffic::RouteLeader(const std::string& vehicle, double range_m, double min_gap_m) const {
  const std::pair<std::string, double> leader = libsumo::Vehicle::getLeader(vehicle, range_m);
  if (leader.first.empty()) return LeaderReading{};
  if (leader.second > 0) return LeaderReading{leader.first, leader.second + min_gap_m};
  // Inside the minGap SUMO may report 0 instead of the gap: measured (1.15), a leader on the next lane
  // (a junction's internal lane) at a bumper gap of 0.98 m read as 0, so the minGap of 2 m came back and
  // the gap stayed 2 m while the car ran into it. There the gap from the front-bumper positions and the
  // leader's length (exact on a straight approach) is taken when it is smaller.
  const libsumo::TraCIPosition ego = libsumo::Vehicle::getPosition(vehicle), lead = libsumo::Vehicle::getPosition(leader.first);
  const double from_positions_m = std::hypot(ego.x - lead.x, ego.y - lead.y) - libsumo::Vehicle::getLength(leader.first);
  return LeaderReading{leader.first, std::min(leader.second + min_gap_m, from_positions_m)};
}

double LibsumoTraffic::Width(const std::string& vehicle) const {
  return GuardVehicle("Vehicle::getWidth", vehicle, [&] { return libsumo::Vehicle::getWidth(vehicle); });
}

double LibsumoTraffic::DesiredSpeed(const std::string& vehicle) const {
  return GuardVehicle("Vehicle::getAllowedSpeed", vehicle, [&] { return libsumo::Vehicle::getAllowedSpeed(vehicle); });
}

double LibsumoTraffic::Decel(const std::string& vehicle) const {
  return GuardVehicle("Vehicle::getDecel", vehicle, [&] { return libsumo::Vehicle::getDecel(vehicle); });
}

void LibsumoTraffic::SetModes(const std::string& vehicle, int speed_mode, int lane_change_mode) {
  GuardVehicle("Vehicle::setSpeedMode", vehicle, [&] {
    libsumo::Vehicle::setSpeedMode(vehicle, speed_mode);
    if (lane_change_mode >= 0) libsumo::Vehicle::setLaneChangeMode(vehicle, lane_change_mode);
    return 0;
  });
}

void LibsumoTraffic::SetSpeed(const std::string& vehicle, double speed_mps) {
  GuardVehicle("Vehicle::setSpeed", vehicle, [&] {
    libsumo::Vehicle::setSpeed(vehicle, speed_mps);
    return 0;
  });
}

void LibsumoTraffic::Advance() {
  Guard("Simulation::step", [&] {
    libsumo::Simulation::step();
    colliding_vehicle_steps_ += libsumo::Simulation::getCollidingVehiclesNumber();
    return 0;
  });
}

void LibsumoTraffic::ReadChanges(StepChanges& out) const {
  out.clear();
  Guard("step changes", [&] {
    out.arrived = libsumo::Simulation::getArrivedIDList();
    out.starting_teleport = libsumo::Simulation::getStartingTeleportIDList();
    out.ending_teleport = libsumo::Simulation::getEndingTeleportIDList();
    out.departed = libsumo::Simulation::getDepartedIDList();
    for (const libsumo::TraCICollision& c : libsumo::Simulation::getCollisions()) out.collisions.push_back({c.collider, c.victim, c.type});
    return 0;
  });
}

}  // namespace aida::sumo
