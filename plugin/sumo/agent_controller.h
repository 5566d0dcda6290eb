// Trained driver models drive SUMO vehicles: the controller behind `aida-sumo`, and the C++ API for
// embedding it in your own libsumo program (DESIGN.md sec. 6).
//
//   libsumo::Simulation::load({... aida::sumo::PinnedSumoOptions(seed) ...});
//   aida::sumo::LibsumoTraffic traffic;                 // sumo_session.h: the running simulation
//   aida::sumo::AgentController controller(traffic, options);  // loads and validates every model (InputError)
//   while (libsumo::Simulation::getMinExpectedNumber() > 0) controller.Step();  // or BeforeStep(); step; AfterStep()
//   controller.summary();
//
// The controller sees the simulation only through Traffic (traffic.h): it includes no libsumo and is unit
// tested on a scripted road (controller_core_test.cc).
//
// Which vehicles: a vehicle whose vType carries <param key="aida.model" value="model.json"/>, or whose type
// is mapped by ControllerOptions::model_by_type, or (when neither) a seeded share of the others. One agent
// per vehicle, created when it departs, released when it arrives, is removed, starts a teleport or vanishes
// (a teleported vehicle gets a fresh agent when it reappears); beliefs and GRU state live with the vehicle.
//
// Each step, per controlled vehicle: speed v and leader from the traffic (the bumper gap preprocessing
// computes; no leader within 60 m is the no-lead observation, and then, for BC and AIDA, the free-road law
// drives: ControllerOptions::free_road_law), the agent's acceleration a clipped to the vType's [-emergencyDecel, accel] (the
// physical bounds), and setSpeed(max(0, v + a dt)) under the configured speed mode; with the envelope on,
// that speed is first filtered by it (safety_envelope.h; the leader is then looked for as far ahead as the
// follower's stopping distance, beyond the 60 m of the observation). The realised acceleration (v' - v) / dt of a step is known when the next one reads v', and is
// reported then (step callback) beside the commanded one. A car-following step whose observation lies
// outside the training support the model file records is counted per model (SupportTally), and driven by the
// free-road law's IDM with ControllerOptions::outside_support_law. BeforeStep works in phases: read all vehicles
// from SUMO, step all agents of each model together (models::FleetObserver: one matrix-matrix product per
// layer for the BC networks), sample and command all speeds.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "features/car_following_features.h"
#include "model_io/agent_factory.h"
#include "sumo/contacts.h"
#include "sumo/safety_envelope.h"
#include "sumo/traffic.h"

namespace aida::sumo {

inline const std::string kModelParameter = "aida.model";

struct ControllerOptions {
  std::map<std::string, std::string> model_by_type;  // vType id -> model file; overrides the vType's param
  std::string share_model;                           // model for a random share of the other vehicles
  double share = 0;                                  // in [0, 1]
  std::string share_vclass = "passenger";            // only vehicles of this vClass join the share ("" = all)
  // SUMO speed mode of controlled vehicles: 0 = the model alone (no safe-speed, acceleration or
  // deceleration bounds; collisions can happen and are counted), 31 = SUMO's safety envelope kept.
  int speed_mode = 0;
  int lane_change_mode = -1;  // -1 keeps SUMO's default
  std::uint64_t seed = 0;     // each vehicle's sampling stream: seed and vehicle id
  // Find new vehicles by comparing the vehicle list with the known ones instead of SUMO's departed and
  // ending-teleport lists, which sumo-gui (1.15, in-process) leaves empty: measured, 0 of 506 departures
  // in 600 s reported. Needed for GUI runs; costs one id list per step.
  bool attach_from_id_list = false;
  // The minimal-intervention envelope (safety_envelope.h) between every model and SUMO, with this
  // standstill margin; off when negative. Its condition assumes the follower brakes at its vType's decel
  // (Gipps, Krauss), or with envelope_assumes_emergency at its emergencyDecel: fewer, later, harder
  // interventions.
  double envelope_margin_m = -1;
  bool envelope_assumes_emergency = false;
  // With no leader within the observation's 60 m, a learned model (BC, AIDA) is outside the data it was
  // trained on: every training step has a lead within 60 m (DESIGN.md sec. 3), and the no-lead observation
  // (60 m, 0, 0) reads as a lead 60 m ahead at the ego's own speed, so a car at rest stays at rest. With the
  // free-road law on, such a step is driven by IDM with the vType's accel, decel, minGap and tau and
  // v_des = Traffic::DesiredSpeed (SUMO's own drivers' desired speed), while the agent still observes the
  // step (its belief or recurrent state runs on): a = accel [1 - (v / v_des)^4 - (s* / s)^2] behind a leader
  // farther than 60 m but within twice IDM's desired gap s* behind a standing car, else its free-road term
  // a = accel [1 - (v / v_des)^4]. Before the leader term, a law-driven car ran into slower traffic at full
  // speed until the model took over at 60 m (edited AIDA, merging scenario: 29 % of the envelope's
  // interventions followed within 3 s). IDM agents keep their own free-road term.
  bool free_road_law = true;
  // Outside its demonstrations (a car-following step whose observation lies outside the training support the
  // model file records, model_io::FeatureSupport) a learned model (BC, AIDA) extrapolates; with this on, such
  // a step is driven by the same IDM law as the free road (behind the leader), while the agent still
  // observes it. Off by default: the study is of the model. A model file without a recorded support is then
  // refused. Measured (edited AIDA, merging scenario, seeds 1-3): throughput 84-85 % of the no-model run
  // without, 99-100 % with it.
  bool outside_support_law = false;
};

// One controlled vehicle's step, reported when the next step reads its outcome (so a vehicle's last step
// before it arrives is not reported).
struct ControlledStep {
  double time_s = 0;  // start of the step
  const std::string* vehicle = nullptr;
  const std::string* model = nullptr;  // model file
  const std::string* leader = nullptr; // empty when none within 60 m
  features::CarFollowingObservation observation;
  double sampled_accel_mps2 = 0;  // the agent's acceleration (an action's mean), before any bound
  double commanded_accel_mps2 = 0, realised_accel_mps2 = 0;
  bool bounded = false;     // the command was clipped to the vType's [-emergencyDecel, accel]
  bool intervened = false;  // the envelope replaced the command
  bool free_road = false;   // the free-road law drove this step, not the model (ControllerOptions::free_road_law)
  bool outside_support = false;  // the outside-support law drove it (ControllerOptions::outside_support_law)
  double speed_mps = 0;  // after the step
  const models::DriverAgent* agent = nullptr;  // belief and action distribution of this step
};

// How often a model's cars were outside its demonstrations: their steps of car following (a leader within
// 60 m, not the free-road law) whose observation lies outside the training support the model file records
// (model_io::FeatureSupport), per feature (FeatureNames() order) and in total, and how many of those the
// outside-support law drove (ControllerOptions::outside_support_law).
struct SupportTally {
  bool known = false;  // the model file records its support; otherwise nothing is counted
  long steps = 0;      // car-following steps
  long outside = 0;    // of those, with any feature outside the support
  long law_steps = 0;  // of those, driven by the law
  std::array<long, model_io::kNumFeatures> below{}, above{};
  // One car-following step with FeatureSupport::Outside bits `outside_bits`.
  void Count(unsigned outside_bits, bool law);
  double outside_share() const { return steps > 0 ? static_cast<double>(outside) / static_cast<double>(steps) : 0.0; }
};

// Agent lifetime and contacts, as they happen.
struct ControllerEvent {
  enum class Kind { kAttach, kDetach, kCollision, kIntervention } kind = Kind::kAttach;
  double time_s = 0;
  std::string vehicle, other;  // other: the victim of a collision, the leader of an intervention
  // attach: the model file; detach: arrived, teleported or vanished; collision: SUMO's type and the
  // contact class; intervention: the model's and the applied speed
  std::string detail;
};

// One vType's share of a model's steps. The envelope judges a car by the braking its vType allows (its
// decel, or emergencyDecel with --envelope-braking emergency), which the model does not see: the same model
// can need the envelope more often in one vType than in another.
struct TypeTally {
  double envelope_braking_mps2 = 0;  // b_f of the envelope's condition for this vType
  long agent_steps = 0, interventions = 0;
};

struct ControllerSummary {
  std::map<std::string, long> vehicles_by_model;  // vehicles that got an agent
  long agent_steps = 0;
  long clipped_steps = 0;        // realised acceleration differs from the commanded one by > 1e-6 m/s^2
  long released_arrived = 0, released_teleported = 0, released_vanished = 0;
  long bounded_steps = 0;        // commands clipped to the vType's [-emergencyDecel, accel]
  long collisions = 0;           // distinct collider/victim contacts, counted once while they last
  long controlled_collisions = 0;  // of those, involving a controlled vehicle
  long primary_contacts = 0, secondary_contacts = 0, cut_in_contacts = 0;  // contacts.h
  double mean_controlled_speed_mps = 0;
  // Per model file: agent steps, envelope interventions and steps driven by the free-road law.
  std::map<std::string, long> agent_steps_by_model, interventions_by_model, free_road_steps_by_model;
  std::map<std::string, SupportTally> support_by_model;
  std::map<std::string, std::map<std::string, TypeTally>> by_model_and_type;  // model file -> vType id -> tally
};

// Wall time the controller spent by phase, summed over steps, in seconds (`aida-sumo bench` reports it per
// vehicle-step).
struct ControllerTimes {
  double read_s = 0;        // BeforeStep: speeds and leaders from the traffic
  double report_s = 0;      // BeforeStep: the previous step's outcome, to the summary and the step callback
  double agents_s = 0;      // BeforeStep: the agents observe and act; limits, envelope, free-road law
  double command_s = 0;     // BeforeStep: the speed commands to the traffic
  double after_step_s = 0;  // AfterStep: contacts, arrivals, teleports, departures
};

class AgentController {
 public:
  // Loads every model named by the options and by the vTypes of `traffic`; InputError naming the vType and
  // the file when a model is missing, malformed or for other features. `traffic` outlives the controller.
  AgentController(Traffic& traffic, ControllerOptions options);

  // Before the simulation's step: agents for vehicles that departed, releases, observe, act, command.
  void BeforeStep();
  // After the simulation's step: collisions, arrivals, teleports and departures.
  void AfterStep();
  // BeforeStep, Traffic::Advance, AfterStep.
  void Step();

  void set_step_callback(std::function<void(const ControlledStep&)> callback) { callback_ = std::move(callback); }
  void set_event_callback(std::function<void(const ControllerEvent&)> callback) { event_callback_ = std::move(callback); }
  // Every contact onset, explained (contacts.h).
  void set_contact_callback(std::function<void(const Contact&)> callback) { contact_callback_ = std::move(callback); }
  // The loaded models: file and contents, in the order they were first needed.
  std::vector<std::pair<std::string, const model_io::ModelFile*>> models() const;
  const ControllerSummary& summary() const;
  const ControllerTimes& times() const { return times_; }
  std::size_t num_controlled() const { return vehicles_.size(); }
  // True when `vehicle` is driven by an agent now.
  bool controls(const std::string& vehicle) const { return index_.count(vehicle) > 0; }
  double step_s() const { return step_s_; }
  // What the last step changed, as AfterStep read it from the traffic (callers need not read it again).
  const StepChanges& last_changes() const { return changes_; }

 private:
  struct Model {
    std::string path;
    std::unique_ptr<model_io::AgentFactory> factory;
    std::unique_ptr<models::FleetObserver> fleet;  // steps all of this model's agents together
    // This step's members of the fleet and their observations (capacity kept across steps).
    std::vector<models::DriverAgent*> members;
    std::vector<features::CarFollowingObservation> observations;
    bool free_road_law = false;  // the free-road law drives its vehicles without a leader within 60 m (not for IDM)
    bool outside_support_law = false;  // the law drives its steps outside the training support (not for IDM)
    long agent_steps = 0, interventions = 0, free_road_steps = 0;  // per model; copied into the summary when it is read
    SupportTally support;
    std::vector<std::pair<std::string, TypeTally>> types;  // by vType id, in order of first attach
  };
  struct Vehicle {
    std::string id;
    int model = -1;
    std::size_t type = 0;                  // its vType's slot in models_[model].types
    std::unique_ptr<models::DriverAgent> agent;
    std::unique_ptr<std::mt19937_64> rng;  // on the heap: the hot per-vehicle data stays small
    double max_accel_mps2 = 0;             // the vType's accel
    double decel_mps2 = 0;                 // the vType's decel
    double min_gap_m = 0;                  // the vType's minGap
    double tau_s = 1;                      // the vType's tau
    EnvelopeVehicle limits;                // the envelope's braking assumption and the vType's emergencyDecel
    AccelerationHistory history;           // the last 3 s, for contacts
    double speed_mps = 0;                  // at the start of this step
    double commanded_mps = 0, commanded_accel_mps2 = 0, sampled_accel_mps2 = 0;
    bool commanded = false;                // commanded in the previous step (its outcome is pending)
    bool bounded = false, intervened = false, free_road = false;
    bool following = false;                // a leader within 60 m this step (so not the free-road law's)
    bool outside_support = false;          // the outside-support law drove this step
    unsigned support_bits = 0;             // this step's FeatureSupport::Outside bits (when following)
    double step_time_s = 0;                // start of the commanded step
    std::string leader;
    double leader_width_m = 0;             // cached while the leader stays the same
    double leader_decel_mps2 = 0;
    double leader_since_s = 0, leader_entry_gap_m = 0;  // when the leader became the leader, and its gap then
    double leader_gap_m = 0, leader_speed_mps = 0;  // this step's, also beyond the 60 m observation range
    // The leader as it binds and as the agent observes it: a car in merge order still alongside is a
    // standing car at the merge point; any other, the reading itself.
    double bound_gap_m = 0, bound_speed_mps = 0;
    double leader_merge_point_m = std::numeric_limits<double>::quiet_NaN();  // this step's LeaderReading::merge_point_m
    std::size_t leader_slot = SIZE_MAX;    // the leader's slot in vehicles_ when last found there
    features::CarFollowingObservation observation;
  };

  int ModelIndex(const std::string& path, const std::string& context);
  int ModelForType(const std::string& type_id);  // -1 when the type names none
  void Attach(const std::string& vehicle);
  void Release(const std::string& vehicle, long ControllerSummary::*counter, const char* reason);
  void Notify(ControllerEvent::Kind kind, const std::string& vehicle, const std::string& other, const std::string& detail);
  void Report(Vehicle& v, double speed_after_mps);
  // v's leader when it is controlled too (its speed is then in the table), else nullptr.
  const Vehicle* ControlledLeader(Vehicle& v) const;
  double LeaderSpeed(const std::string& leader) const;  // an uncontrolled leader's, from the traffic
  // How far the free-road law looks for a leader: twice IDM's desired gap behind a standing car, where IDM's
  // interaction term is a quarter of its accel (0 for a vType without accel or decel: the free-road term).
  double FreeRoadLookahead(const Vehicle& v) const;
  // The law of ControllerOptions::free_road_law and outside_support_law: IDM behind the leader (beyond 60 m for
  // the free road, within it outside the support), else its free-road term.
  double FreeRoadAcceleration(const Vehicle& v) const;
  // The model's acceleration bounded by the vType, then through the envelope: the speed to command.
  void Command(Vehicle& v, double accel_mps2, double time_s);
  ContactParty Party(const std::string& vehicle) const;
  void RecordContact(const std::string& collider, const std::string& victim, const std::string& type);

  Traffic& traffic_;
  ControllerOptions options_;
  double step_s_ = 0.1;
  std::vector<Model> models_;
  std::unordered_map<std::string, int> model_of_type_;  // cached per vType
  std::vector<Vehicle> vehicles_;                       // controlled now; order follows attach/release events
  std::unordered_map<std::string, std::size_t> index_;  // id -> position in vehicles_
  std::unordered_set<std::string> not_driven_;  // attach_from_id_list: vehicles Attach declined (no model)
  std::vector<std::pair<std::string, std::string>> colliding_;  // contacts of the previous step
  StepChanges changes_;                                         // of the last step (capacity kept)
  std::function<void(const ControlledStep&)> callback_;
  std::function<void(const ControllerEvent&)> event_callback_;
  std::function<void(const Contact&)> contact_callback_;
  std::optional<SafetyEnvelope> envelope_;
  mutable ControllerSummary summary_;  // the per-model maps are filled from models_ by summary()
  double speed_sum_mps_ = 0;
  ControllerTimes times_;
  std::vector<std::optional<double>> speeds_read_;  // this step's speed per vehicles_ entry, none when vanished (capacity kept)
};

}  // namespace aida::sumo
