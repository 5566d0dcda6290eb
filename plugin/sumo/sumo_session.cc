#include "sumo/sumo_session.h"

#include <libsumo/libsumo.h>

#include <cmath>
#include <cstdlib>

#include "core/error.h"

namespace aida::sumo {
namespace {

// libsumo reports every problem as an exception; turn them into our error type at this edge.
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
    Guard("start sumo-gui", [&] {
      libsumo::Simulation::start(command);
      return 0;
    });
    return;
  }
  Guard("start", [&] {
    libsumo::Simulation::load(arguments);
    return 0;
  });
}

SumoSession::~SumoSession() {
  try {
    libsumo::Simulation::close();
  } catch (...) {
    // Closing must not throw from a destructor; SUMO has already reported the problem.
  }
}

void SumoSession::Step() {
  Guard("step", [&] {
    libsumo::Simulation::step();
    collisions_ += libsumo::Simulation::getCollidingVehiclesNumber();
    return 0;
  });
}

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

}  // namespace aida::sumo
