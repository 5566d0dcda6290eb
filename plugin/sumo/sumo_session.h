// The one boundary to SUMO: an in-process simulation through libsumo, seen by the rest of the project only
// through these plain structs. (DESIGN.md sec. 6: one simulation per process at a time; never a TraCI
// server. Positions from SUMO are front bumpers; angles are degrees clockwise from north.)
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "geometry/polygon.h"
#include "sumo/traffic.h"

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

// The controller's Traffic on the in-process SUMO simulation that is running (started by SumoSession or by
// an embedding program's own libsumo::Simulation::load). Every libsumo::TraCIException becomes an
// InputError naming the call and the vehicle (field "sumo"); a vanished vehicle's Speed is nothing.
class LibsumoTraffic final : public Traffic {
 public:
  double time_s() const override;
  double step_length_s() const override;
  std::vector<std::string> TypeIds() const override;
  std::string TypeParameter(const std::string& type_id, const std::string& key) const override;
  std::vector<std::string> VehicleIds() const override;
  std::string TypeOf(const std::string& vehicle) const override;
  VehicleLimits Limits(const std::string& vehicle) const override;
  std::optional<double> Speed(const std::string& vehicle) const override;
  LeaderReading Leader(const std::string& vehicle, double range_m) const override;
  LeaderReading Leader(const std::string& vehicle, double range_m, double min_gap_m) const override;
  double DesiredSpeed(const std::string& vehicle) const override;
  double Width(const std::string& vehicle) const override;
  double Decel(const std::string& vehicle) const override;
  void SetModes(const std::string& vehicle, int speed_mode, int lane_change_mode) override;
  void SetSpeed(const std::string& vehicle, double speed_mps) override;
  void Advance() override;
  void ReadChanges(StepChanges& out) const override;

  // Vehicles in collision summed over the steps this object advanced.
  long colliding_vehicle_steps() const { return colliding_vehicle_steps_; }

 private:
  // A lane into a merge (a lane other lanes' links enter too), and the approaches of the others: a vehicle
  // on an approach's lane reaches the merge point (the start of the merged lane) after `to_merge_m - lane
  // position`.
  struct MergeApproach {
    std::string lane;
    double to_merge_m = 0;      // the lane's length plus the internal lane's after it
    double stop_line_m = -1;    // the stop line's distance before the merge point (< 0: past it, in the junction)
    bool has_priority = false;  // its link has the right of way
  };
  struct Merge {
    std::string merged_edge;  // the edge the link enters
    MergeApproach own;        // the lane's own approach (`lane` unused)
    std::vector<MergeApproach> foes;
  };
  struct Incoming {
    std::string from, via;  // the lane the link leaves and its internal lane ("" when none)
    bool has_priority = false;
  };
  // Appends to `out` the leaders of `vehicle` (on lane `lane`) at the merge ahead, when it is within
  // `range_m`: the vehicles ahead of it in the order they reach the merge point (for a car with the right of
  // way or already in the junction, only those that can no longer stop before theirs), at the bumper gap
  // they will have once merged; and the stop line while a car with the right of way is due there first.
  void AddMergeLeaders(const std::string& vehicle, const std::string& lane, double range_m, std::vector<LeaderReading>& out) const;
  const std::vector<Merge>& MergesOf(const std::string& lane) const;
  // A vehicle off its lane's centre line (a continuous lane change), with the lane beside that it also
  // occupies.
  struct Straddler {
    std::string id, other_lane;
    double front_m = 0, length_m = 0;  // lane position of its front bumper (the same along both lanes of the edge)
  };
  // Every straddling vehicle of the present step: read once per step for all the step's Leader calls (the
  // car's own straddling and the cars changing onto its lane both come from it).
  const std::vector<Straddler>& Straddlers() const;
  // While a lane change moves a car (`self`) sideways (SUMO's lanechange.duration), the nearest leader on
  // the lane it straddles, or none.
  LeaderReading StraddledLaneLeader(const Straddler& self) const;
  // The nearest of `straddlers` ahead that a lane change in progress puts partly onto `vehicle`'s lane from
  // the lane beside (SUMO's followers see its shadow there; getLeader does not report it until it is past
  // halfway), or none.
  LeaderReading ChangerIntoLaneLeader(const std::string& vehicle, const std::vector<Straddler>& straddlers) const;
  // getLeader's leader on the route's lanes, at its bumper gap.
  LeaderReading RouteLeader(const std::string& vehicle, double range_m, double min_gap_m) const;

  // What the running simulation can have, read on the first Leader call (incoming_ with it).
  struct NetworkFeatures {
    bool lane_changes_take_time = false;  // lanechange.duration > 0 or the sublane model
    bool yield_merges = false;            // some lane's link without priority enters a lane others enter too
  };
  const NetworkFeatures& Features() const;

  long colliding_vehicle_steps_ = 0;
  mutable std::optional<NetworkFeatures> features_;
  // By lane id, filled on first use (the network does not change during a run).
  mutable std::unordered_map<std::string, std::vector<Merge>> merges_;
  mutable std::vector<LeaderReading> merge_leaders_;  // AddMergeLeaders' output, capacity reused
  mutable std::vector<Straddler> straddlers_;  // Straddlers() of the step at straddlers_time_s_
  mutable double straddlers_time_s_ = -1;
  // Every non-internal lane's links by the lane they enter.
  mutable std::unordered_map<std::string, std::vector<Incoming>> incoming_;
};

// An in-process SUMO simulation; destroying it closes the simulation. Throws InputError (field "sumo")
// when SUMO refuses to start (bad config, missing file); libsumo errors never escape unconverted.
// With `gui`, sumo-gui opens in this process (Debian's libsumo links the GUI; no TraCI socket), started
// and closed with the run (--start --quit-on-end); it needs a display (xvfb-run without one). Its close
// keeps SUMO's GUI close from hanging (select_waker.h says how).
class SumoSession {
 public:
  explicit SumoSession(const std::vector<std::string>& arguments, bool gui = false);
  ~SumoSession();
  SumoSession(const SumoSession&) = delete;
  SumoSession& operator=(const SumoSession&) = delete;

  void Step();                 // advances by one step length (traffic().Advance())
  double time_s() const;
  int min_expected_vehicles() const;

  std::vector<std::string> VehicleIds() const;
  long VehicleCount() const;
  VehicleSnapshot Vehicle(const std::string& id) const;
  void Vehicles(std::vector<VehicleSnapshot>& out) const;  // all vehicles in the network, reusing `out`

  std::vector<std::string> LaneIds() const;
  LaneGeometry Lane(const std::string& id) const;

  // Vehicles in collision summed over the steps (Step or traffic().Advance).
  long num_collisions() const { return traffic_.colliding_vehicle_steps(); }

  // The running simulation as the controller's Traffic.
  Traffic& traffic() { return traffic_; }

  // Closed-loop and replay helpers (each an InputError naming the call and vehicle on failure).
  long ArrivedCount() const;                                    // vehicles that arrived in the last step
  double LanePosition(const std::string& vehicle) const;        // front bumper along its lane, m
  geometry::Point FrontPosition(const std::string& vehicle) const;  // front bumper centre, m
  void Remove(const std::string& vehicle);
  // sumo-gui only: colour, generic parameter, and the view (zoom %, tracked vehicle, screenshot file).
  void SetColor(const std::string& vehicle, int r, int g, int b);
  void SetParameter(const std::string& vehicle, const std::string& key, const std::string& value);
  void SetGuiZoom(double percent);
  void TrackInGui(const std::string& vehicle);
  void Screenshot(const std::string& file);

 private:
  LibsumoTraffic traffic_;
  std::vector<pid_t> gui_threads_;  // the threads sumo-gui's start created (none without the GUI)
};

}  // namespace aida::sumo
