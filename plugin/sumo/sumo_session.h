// The one boundary to SUMO: an in-process simulation through libsumo, seen by the rest of the project only
// through these plain structs. (DESIGN.md sec. 6: one simulation per process at a time; never a TraCI
// server. Positions from SUMO are front bumpers; angles are degrees clockwise from north.)
#pragma once

#include <string>
#include <vector>

#include "geometry/polygon.h"

namespace aida::sumo {

// Options every project run pins (DESIGN.md sec. 6), before the caller's own arguments.
std::vector<std::string> PinnedSumoOptions(int seed);

struct VehicleSnapshot {
  std::string id;
  std::string type_id;
  std::string lane_id;
  geometry::Point front_m = geometry::Point::Zero();  // front bumper centre, SUMO's getPosition
  double angle_deg = 0;   // SUMO navigation angle: 0 = north, clockwise
  double speed_mps = 0;
  double length_m = 0, width_m = 0;

  // Heading in the map's mathematical convention (0 = east, counter-clockwise), radians.
  double yaw_rad() const;
  // Centre of the vehicle box: front bumper moved back by half the length along the heading.
  geometry::Point centre_m() const;
};

struct LaneGeometry {
  std::string id;       // e.g. "wb_acc_1" or internal ":wM2_0_0"
  std::string edge_id;
  double width_m = 0;
  std::vector<geometry::Point> shape_m;
  std::vector<std::string> successors;  // lanes reached over links (internal lane when there is one)
  double length_m = 0;  // SUMO's lane length, the range of positions (may differ from the shape's length)
};

// An in-process SUMO simulation; destroying it closes the simulation. Throws InputError (field "sumo")
// when SUMO refuses to start (bad config, missing file); libsumo errors never escape unconverted.
// With `gui`, sumo-gui opens in this process (Debian's libsumo links the GUI; no TraCI socket), started
// and closed with the run (--start --quit-on-end); it needs a display (xvfb-run without one).
class SumoSession {
 public:
  explicit SumoSession(const std::vector<std::string>& arguments, bool gui = false);
  ~SumoSession();
  SumoSession(const SumoSession&) = delete;
  SumoSession& operator=(const SumoSession&) = delete;

  void Step();                 // advances by one step length
  double time_s() const;
  int min_expected_vehicles() const;

  std::vector<std::string> VehicleIds() const;
  long VehicleCount() const;
  VehicleSnapshot Vehicle(const std::string& id) const;
  void Vehicles(std::vector<VehicleSnapshot>& out) const;  // all vehicles in the network, reusing `out`

  std::vector<std::string> LaneIds() const;
  LaneGeometry Lane(const std::string& id) const;

  long num_collisions() const { return collisions_; }

 private:
  long collisions_ = 0;
};

}  // namespace aida::sumo
