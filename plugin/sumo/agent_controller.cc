#include "sumo/agent_controller.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/error.h"
#include "core/random.h"
#include "model_io/model_file.h"
#include "models/idm.h"

namespace aida::sumo {
namespace {

// FNV-1a of the id mixed with the seed by SplitMix64: a per-vehicle stream independent of insertion order.
std::uint64_t VehicleSeed(std::uint64_t seed, const std::string& id) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : id) h = (h ^ c) * 1099511628211ULL;
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (h | 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

void SupportTally::Count(unsigned outside_bits, bool law) {
  for (int k = 0; k < model_io::kNumFeatures; ++k) {
    below[k] += (outside_bits >> k) & 1u;
    above[k] += (outside_bits >> (model_io::kNumFeatures + k)) & 1u;
  }
  ++steps;
  outside += outside_bits != 0;
  law_steps += law;
}

AgentController::AgentController(Traffic& traffic, ControllerOptions options) : traffic_(traffic), options_(std::move(options)) {
  if (!(options_.share >= 0 && options_.share <= 1)) {
    throw InputError({"controller", 0, "share"}, "share of model-driven vehicles must be in [0, 1], got " + std::to_string(options_.share));
  }
  if (options_.share > 0 && options_.share_model.empty()) throw InputError({"controller", 0, "share_model"}, "a share needs a model");
  step_s_ = traffic_.step_length_s();
  if (options_.envelope_margin_m >= 0) envelope_.emplace(options_.envelope_margin_m, step_s_);
  for (const auto& [type, path] : options_.model_by_type) ModelIndex(path, "vType '" + type + "'");
  if (!options_.share_model.empty()) ModelIndex(options_.share_model, "the share model");
  // Fail at start for every vType of the loaded scenario that names a model.
  for (const std::string& type : traffic_.TypeIds()) ModelForType(type);
  // Vehicles already driving when an embedding program creates the controller.
  for (const std::string& id : traffic_.VehicleIds()) Attach(id);
}

int AgentController::ModelIndex(const std::string& path, const std::string& context) {
  for (std::size_t i = 0; i < models_.size(); ++i) {
    if (models_[i].path == path) return static_cast<int>(i);
  }
  try {
    Model m;
    m.path = path;
    m.factory = std::make_unique<model_io::AgentFactory>(model_io::ReadModelFile(path), path);
    m.fleet = m.factory->Make()->MakeFleetObserver();
    const bool learned = m.factory->model().model_type != "idm";  // the laws drive BC and AIDA cars only
    m.free_road_law = options_.free_road_law && learned;
    m.support.known = m.factory->model().discretisation.support.known();
    m.outside_support_law = options_.outside_support_law && learned;
    if (m.outside_support_law && !m.support.known) {
      throw InputError({path, 0, "discretisation.support"},
                       "the outside-support law needs the training support, which this model file does not record (trained before it existed: "
                       "retrain it, or drive without the law)");
    }
    models_.push_back(std::move(m));
  } catch (const InputError& e) {
    throw InputError({context, 0, kModelParameter}, std::string("cannot drive with this model: ") + e.what());
  }
  return static_cast<int>(models_.size() - 1);
}

int AgentController::ModelForType(const std::string& type_id) {
  const auto cached = model_of_type_.find(type_id);
  if (cached != model_of_type_.end()) return cached->second;
  int index = -1;
  const auto mapped = options_.model_by_type.find(type_id);
  if (mapped != options_.model_by_type.end()) {
    index = ModelIndex(mapped->second, "vType '" + type_id + "'");
  } else {
    const std::string path = traffic_.TypeParameter(type_id, kModelParameter);
    if (!path.empty()) index = ModelIndex(path, "vType '" + type_id + "'");
  }
  model_of_type_[type_id] = index;
  return index;
}

void AgentController::Attach(const std::string& id) {
  if (index_.count(id)) return;
  const VehicleLimits limits = traffic_.Limits(id);
  int model = ModelForType(limits.type_id);
  if (model < 0 && options_.share > 0 && (options_.share_vclass.empty() || limits.vehicle_class == options_.share_vclass)) {
    std::mt19937_64 draw(VehicleSeed(options_.seed ^ 0x5A17ULL, id));
    if (Uniform01(draw) < options_.share) model = ModelIndex(options_.share_model, "the share model");
  }
  if (model < 0) return;
  Vehicle v;
  v.id = id;
  v.model = model;
  v.agent = models_[model].factory->Make();
  v.agent->Reset();
  v.rng = std::make_unique<std::mt19937_64>(VehicleSeed(options_.seed, id));
  v.max_accel_mps2 = limits.accel_mps2;
  v.decel_mps2 = limits.decel_mps2;
  v.min_gap_m = limits.min_gap_m;
  v.tau_s = limits.tau_s;
  v.limits.emergency_decel_mps2 = std::max(v.decel_mps2, limits.emergency_decel_mps2);
  v.limits.decel_mps2 = options_.envelope_assumes_emergency ? v.limits.emergency_decel_mps2 : v.decel_mps2;
  auto& types = models_[model].types;
  const auto type = std::find_if(types.begin(), types.end(), [&](const auto& t) { return t.first == limits.type_id; });
  v.type = static_cast<std::size_t>(type - types.begin());
  if (type == types.end()) types.push_back({limits.type_id, {v.limits.decel_mps2, 0, 0}});
  traffic_.SetModes(id, options_.speed_mode, options_.lane_change_mode);
  index_[id] = vehicles_.size();
  vehicles_.push_back(std::move(v));
  ++summary_.vehicles_by_model[models_[model].path];
  Notify(ControllerEvent::Kind::kAttach, id, "", models_[model].path);
}

const ControllerSummary& AgentController::summary() const {
  for (const Model& m : models_) {
    summary_.agent_steps_by_model[m.path] = m.agent_steps;
    summary_.interventions_by_model[m.path] = m.interventions;
    summary_.free_road_steps_by_model[m.path] = m.free_road_steps;
    summary_.support_by_model[m.path] = m.support;
    auto& by_type = summary_.by_model_and_type[m.path];
    for (const auto& [type_id, tally] : m.types) by_type[type_id] = tally;
  }
  return summary_;
}

std::vector<std::pair<std::string, const model_io::ModelFile*>> AgentController::models() const {
  std::vector<std::pair<std::string, const model_io::ModelFile*>> out;
  for (const Model& m : models_) out.emplace_back(m.path, &m.factory->model());
  return out;
}

void AgentController::Notify(ControllerEvent::Kind kind, const std::string& vehicle, const std::string& other, const std::string& detail) {
  if (!event_callback_) return;
  ControllerEvent e;
  e.kind = kind;
  e.time_s = traffic_.time_s();
  e.vehicle = vehicle;
  e.other = other;
  e.detail = detail;
  event_callback_(e);
}

void AgentController::Release(const std::string& id, long ControllerSummary::*counter, const char* reason) {
  const auto it = index_.find(id);
  if (it == index_.end()) return;
  const std::size_t i = it->second;
  index_.erase(it);
  if (i + 1 != vehicles_.size()) {  // swap-remove; the order of vehicles does not change any result
    vehicles_[i] = std::move(vehicles_.back());
    index_[vehicles_[i].id] = i;
  }
  vehicles_.pop_back();
  ++(summary_.*counter);
  Notify(ControllerEvent::Kind::kDetach, id, "", reason);
}

void AgentController::Report(Vehicle& v, double speed_after_mps) {
  const double realised_mps2 = (speed_after_mps - v.speed_mps) / step_s_;
  ++summary_.agent_steps;
  Model& m = models_[v.model];
  ++m.agent_steps;
  ++m.types[v.type].second.agent_steps;
  m.free_road_steps += v.free_road;
  if (m.support.known && v.following) m.support.Count(v.support_bits, v.outside_support);
  summary_.clipped_steps += std::abs(realised_mps2 - v.commanded_accel_mps2) > 1e-6;
  v.history.Push(v.commanded_accel_mps2, realised_mps2);
  speed_sum_mps_ += speed_after_mps;
  summary_.mean_controlled_speed_mps = speed_sum_mps_ / static_cast<double>(summary_.agent_steps);
  if (!callback_) return;
  ControlledStep s;
  s.time_s = v.step_time_s;
  s.vehicle = &v.id;
  s.model = &models_[v.model].path;
  s.leader = &v.leader;
  s.observation = v.observation;
  s.sampled_accel_mps2 = v.sampled_accel_mps2;
  s.commanded_accel_mps2 = v.commanded_accel_mps2;
  s.realised_accel_mps2 = realised_mps2;
  s.bounded = v.bounded;
  s.intervened = v.intervened;
  s.free_road = v.free_road;
  s.outside_support = v.outside_support;
  s.speed_mps = speed_after_mps;
  s.agent = v.agent.get();
  callback_(s);
}

double AgentController::LeaderSpeed(const std::string& leader) const {
  const std::optional<double> speed = traffic_.Speed(leader);
  // The traffic just named it as the leader, so it exists; a simulator that says otherwise is broken.
  if (!speed) throw InputError({"traffic", 0, "leader"}, "leader '" + leader + "' has no speed");
  return *speed;
}

const AgentController::Vehicle* AgentController::ControlledLeader(Vehicle& v) const {
  // The slot remembered from the last step is checked first (it moves only on a release).
  if (v.leader_slot < vehicles_.size() && vehicles_[v.leader_slot].id == v.leader) return &vehicles_[v.leader_slot];
  const auto it = index_.find(v.leader);
  if (it == index_.end()) return nullptr;
  v.leader_slot = it->second;
  return &vehicles_[it->second];
}

namespace {
// IDM's interaction term needs sqrt(accel decel) > 0.
bool HasIdmBraking(double accel_mps2, double decel_mps2) { return accel_mps2 > 0 && decel_mps2 > 0; }
}  // namespace

double AgentController::FreeRoadLookahead(const Vehicle& v) const {
  if (!HasIdmBraking(v.max_accel_mps2, v.decel_mps2)) return 0;
  return 2 * models::IdmDesiredGap(v.speed_mps, -v.speed_mps, v.tau_s, v.min_gap_m, v.max_accel_mps2, v.decel_mps2);
}

double AgentController::FreeRoadAcceleration(const Vehicle& v) const {
  constexpr double kMinDesiredSpeed_mps = 0.1;  // a lane closed to the vehicle (limit 0): brake, do not divide by 0
  const double v0_mps = std::max(kMinDesiredSpeed_mps, traffic_.DesiredSpeed(v.id));
  if (v.leader.empty() || !HasIdmBraking(v.max_accel_mps2, v.decel_mps2)) {
    return models::IdmFreeRoadAcceleration(v.speed_mps, v0_mps, v.max_accel_mps2);
  }
  return models::IdmAcceleration(v.speed_mps, v.bound_gap_m, v.bound_speed_mps - v.speed_mps, v0_mps, v.tau_s, v.min_gap_m,
                                 v.max_accel_mps2, v.decel_mps2);
}

void AgentController::Command(Vehicle& v, double accel_mps2, double time_s) {
  v.sampled_accel_mps2 = accel_mps2;
  const double bounded_mps2 = std::clamp(accel_mps2, -v.limits.emergency_decel_mps2, v.max_accel_mps2);
  v.bounded = bounded_mps2 != accel_mps2;
  summary_.bounded_steps += v.bounded;
  v.commanded_mps = std::max(0.0, v.speed_mps + bounded_mps2 * step_s_);
  v.intervened = false;
  if (envelope_ && !v.leader.empty()) {
    const EnvelopeDecision d = envelope_->Filter(v.limits, {v.speed_mps, v.leader_gap_m, v.leader_speed_mps, v.leader_decel_mps2, v.leader_merge_point_m},
                                                 v.commanded_mps);
    if (d.intervened) {
      v.intervened = true;
      Model& m = models_[v.model];
      ++m.interventions;
      ++m.types[v.type].second.interventions;
      Notify(ControllerEvent::Kind::kIntervention, v.id, v.leader,
             fmt::format("model {:.3f} m/s; applied {:.3f} m/s; gap {:.2f} m; leader {:.2f} m/s", v.commanded_mps, d.speed_mps, v.leader_gap_m,
                         v.leader_speed_mps));
      v.commanded_mps = d.speed_mps;
    }
  }
  v.commanded_accel_mps2 = (v.commanded_mps - v.speed_mps) / step_s_;
  v.step_time_s = time_s;
  v.commanded = true;
}

ContactParty AgentController::Party(const std::string& id) const {
  ContactParty p;
  p.vehicle = id;
  const auto it = index_.find(id);
  if (it != index_.end()) {
    const Vehicle& v = vehicles_[it->second];
    p.controlled = true;
    p.model = std::filesystem::path(models_[v.model].path).stem().string();
    p.decel_mps2 = v.decel_mps2;
    p.history = &v.history;
    p.leader = v.leader;
    p.leader_since_s = v.leader_since_s;
    p.leader_entry_gap_m = v.leader_entry_gap_m;
    p.min_gap_m = v.min_gap_m;
  }
  const std::optional<double> speed = traffic_.Speed(id);
  if (!speed) {
    p.speed_mps = std::nan("");  // already removed by SUMO (collision.action remove/teleport)
    if (!p.controlled) p.model = "sumo:?";
    return p;
  }
  p.speed_mps = *speed;
  if (!p.controlled) {
    p.model = "sumo:" + traffic_.TypeOf(id);
    p.decel_mps2 = traffic_.Decel(id);
  }
  return p;
}

void AgentController::RecordContact(const std::string& collider, const std::string& victim, const std::string& type) {
  Contact c;
  c.time_s = traffic_.time_s();
  c.type = type;
  c.striker = Party(collider);
  c.struck = Party(victim);
  c.contact_class = ClassifyContact(c.striker, c.struck);
  summary_.primary_contacts += c.contact_class == ContactClass::kPrimary;
  summary_.secondary_contacts += c.contact_class == ContactClass::kSecondary;
  summary_.cut_in_contacts += c.contact_class == ContactClass::kCutIn;
  Notify(ControllerEvent::Kind::kCollision, collider, victim, type + " " + ContactClassName(c.contact_class));
  if (contact_callback_) contact_callback_(c);
}

namespace {
using Clock = std::chrono::steady_clock;
double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
}  // namespace

void AgentController::BeforeStep() {
  const auto read_start = Clock::now();
  const double time_s = traffic_.time_s();
  // Phase 1: read every vehicle's speed from SUMO, report the outcome of the previous step, then read the
  // leaders (a controlled leader's speed comes from this table: one simulator lookup less per vehicle).
  speeds_read_.clear();
  for (const Vehicle& v : vehicles_) speeds_read_.push_back(traffic_.Speed(v.id));
  const auto report_start = Clock::now();
  std::vector<std::string> vanished;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    Vehicle& v = vehicles_[i];
    if (!speeds_read_[i]) {
      vanished.push_back(v.id);  // removed behind our back (e.g. by the embedding program)
      continue;
    }
    if (v.commanded) Report(v, *speeds_read_[i]);
    v.speed_mps = *speeds_read_[i];
  }
  for (const std::string& id : vanished) Release(id, &ControllerSummary::released_vanished, "vanished");
  const auto leaders_start = Clock::now();
  for (Vehicle& v : vehicles_) {
    // The envelope needs the leader as far as the follower's stopping distance, which may exceed 60 m.
    double lookahead_m = features::kNoLeadGap_m;
    if (envelope_) lookahead_m = std::max(lookahead_m, envelope_->LookaheadDistance(v.limits, v.speed_mps, v.max_accel_mps2));
    if (models_[v.model].free_road_law) lookahead_m = std::max(lookahead_m, FreeRoadLookahead(v));
    const LeaderReading leader = traffic_.Leader(v.id, lookahead_m, v.min_gap_m);
    const double gap_m = leader.gap_m;
    if (leader.id.empty() || gap_m > lookahead_m) {
      v.leader.clear();
      v.observation = features::ObserveNoLead(v.speed_mps);
      continue;
    }
    if (leader.id != v.leader) {
      v.leader = leader.id;
      v.leader_since_s = time_s;
      v.leader_entry_gap_m = gap_m;
      v.leader_width_m = traffic_.Width(v.leader);
      v.leader_decel_mps2 = traffic_.Decel(v.leader);
    }
    const Vehicle* controlled_leader = ControlledLeader(v);
    v.leader_gap_m = gap_m;
    v.leader_merge_point_m = leader.merge_point_m;
    v.leader_speed_mps = leader.stop_line ? 0.0 : controlled_leader ? controlled_leader->speed_mps : LeaderSpeed(v.leader);
    // What the driver sees is the leader as it binds (BindingGap): a car in merge order still alongside is a
    // standing car at the merge point. Its negative merged gap is no distance any model has seen, and IDM
    // reads it as a gap of |gap|: measured (IDM, merging scenario, seed 1, t = 640-644 s), a car accelerated
    // alongside a merging truck 9 m ahead of it until SUMO's lane change put it into the truck.
    v.bound_gap_m = BindingGap(leader);
    v.bound_speed_mps = BindsStanding(leader) ? 0.0 : v.leader_speed_mps;
    v.observation = v.bound_gap_m > features::kNoLeadGap_m ? features::ObserveNoLead(v.speed_mps)
                                                           : features::ObserveGap(v.bound_gap_m, v.speed_mps, v.bound_speed_mps, v.leader_width_m);
  }
  // Phase 2: the agents of each model observe together; then every agent acts.
  const auto agents_start = Clock::now();
  for (Model& m : models_) {
    m.members.clear();
    m.observations.clear();
  }
  for (Vehicle& v : vehicles_) {
    models_[v.model].members.push_back(v.agent.get());
    models_[v.model].observations.push_back(v.observation);
  }
  for (Model& m : models_) m.fleet->Observe(m.members.data(), m.observations.data(), m.members.size());
  for (Vehicle& v : vehicles_) {
    // No leader within the observation's range (the envelope may have found one farther ahead).
    const Model& m = models_[v.model];
    const bool lead_in_range = !v.leader.empty() && v.bound_gap_m <= features::kNoLeadGap_m;
    v.free_road = m.free_road_law && !lead_in_range;
    v.following = lead_in_range;
    v.support_bits = 0;
    if (v.following && m.support.known) {
      const features::CarFollowingObservation& o = v.observation;
      v.support_bits = m.factory->model().discretisation.support.Outside({o.gap_m, o.rel_speed_mps, o.tau_inv_per_s, o.speed_mps});
    }
    v.outside_support = m.outside_support_law && v.support_bits != 0;
    const double accel_mps2 = v.free_road || v.outside_support ? FreeRoadAcceleration(v) : v.agent->SampleAcceleration(*v.rng);
    Command(v, accel_mps2, time_s);
  }
  // Phase 3: command.
  const auto command_start = Clock::now();
  for (const Vehicle& v : vehicles_) traffic_.SetSpeed(v.id, v.commanded_mps);
  const auto end = Clock::now();
  times_.read_s += Seconds(report_start - read_start) + Seconds(agents_start - leaders_start);
  times_.report_s += Seconds(leaders_start - report_start);
  times_.agents_s += Seconds(command_start - agents_start);
  times_.command_s += Seconds(end - command_start);
}

void AgentController::AfterStep() {
  const auto start = Clock::now();
  traffic_.ReadChanges(changes_);
  // Contacts first, while their parties are still attached: with a collision action that removes or
  // teleports them, SUMO lists them as arrived or teleporting in the same step. Counted once, when they
  // start (with --collision.action warn they last while overlapping).
  std::vector<std::pair<std::string, std::string>> now;
  for (const CollisionReading& c : changes_.collisions) {
    now.emplace_back(c.collider, c.victim);
    if (std::find(colliding_.begin(), colliding_.end(), now.back()) != colliding_.end()) continue;
    ++summary_.collisions;
    summary_.controlled_collisions += controls(c.collider) || controls(c.victim);
    RecordContact(c.collider, c.victim, c.type);
  }
  colliding_ = std::move(now);
  for (const std::string& id : changes_.arrived) Release(id, &ControllerSummary::released_arrived, "arrived");
  for (const std::string& id : changes_.starting_teleport) Release(id, &ControllerSummary::released_teleported, "teleported");
  if (options_.attach_from_id_list) {
    for (const std::string& id : traffic_.VehicleIds()) {
      if (index_.count(id) || not_driven_.count(id)) continue;
      Attach(id);
      if (!index_.count(id)) not_driven_.insert(id);
    }
  } else {
    for (const std::string& id : changes_.departed) Attach(id);
    for (const std::string& id : changes_.ending_teleport) Attach(id);
  }
  times_.after_step_s += Seconds(Clock::now() - start);
}

void AgentController::Step() {
  BeforeStep();
  traffic_.Advance();
  AfterStep();
}

}  // namespace aida::sumo
