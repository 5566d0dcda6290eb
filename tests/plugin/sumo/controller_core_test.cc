// The controller core without SUMO: AgentController on a scripted one-lane road (FakeTraffic) checks
// attach, release on arrival and on vanishing, a model-driven leader read from the controller's own table,
// the physical bounds, the steps outside the training support, contacts counted once, the envelope's tallies
// by vType, and the fleet path (all agents of a model observed together) against one agent at a time; and the
// envelope audit of every driver's own speeds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "model_io/agent_factory.h"
#include "model_io/model_file.h"
#include "sumo/agent_controller.h"
#include "sumo/envelope_audit.h"
#include "sumo/traffic.h"
#include "test_util/model_files.h"
#include "test_util/synthetic_road.h"

namespace aida::sumo {
namespace {

// A one-lane road of `length_m`: vehicles keep their speed unless commanded (SetSpeed: the speed at the end
// of the next step), move by x' = x + v' dt (SUMO's Euler update), arrive past the end, and collide when a
// follower's front passes its leader's rear; a striker never passes through (it stays 0.1 m behind the
// struck vehicle's front at no more than its speed), so a contact lasts until the two part.
class FakeTraffic final : public Traffic {
 public:
  struct Type {
    std::string model;
    VehicleLimits limits;
  };
  struct Car {
    std::string id, type;
    double front_m = 0, speed_mps = 0, length_m = 4.5, width_m = 1.8;
    double commanded_mps = -1;  // < 0: none for the next step
    int speed_mode = -1;
  };

  explicit FakeTraffic(double length_m) : length_m_(length_m) {}

  void AddType(const std::string& id, const std::string& model, double accel = 2.6, double decel = 4.5, double emergency = 9.0,
               double tau = 1.0) {
    Type t;
    t.model = model;
    t.limits = {id, "passenger", 2.5, accel, decel, emergency, tau};
    types_[id] = t;
  }
  // Departs in the next step.
  void Depart(const std::string& id, const std::string& type, double front_m, double speed_mps) {
    pending_.push_back({id, type, front_m, speed_mps});
  }
  void Vanish(const std::string& id) { cars_.erase(Find(id)); }
  Car& car(const std::string& id) { return *Find(id); }
  int speed_reads(const std::string& id) const { return speed_reads_.count(id) ? speed_reads_.at(id) : 0; }

  double time_s() const override { return time_s_; }
  double step_length_s() const override { return 0.1; }
  std::vector<std::string> TypeIds() const override {
    std::vector<std::string> ids;
    for (const auto& [id, t] : types_) ids.push_back(id);
    return ids;
  }
  std::string TypeParameter(const std::string& type_id, const std::string& key) const override {
    return key == kModelParameter ? types_.at(type_id).model : "";
  }
  std::vector<std::string> VehicleIds() const override {
    std::vector<std::string> ids;
    for (const Car& c : cars_) ids.push_back(c.id);
    return ids;
  }
  std::string TypeOf(const std::string& vehicle) const override { return Find(vehicle)->type; }
  VehicleLimits Limits(const std::string& vehicle) const override { return types_.at(Find(vehicle)->type).limits; }
  std::optional<double> Speed(const std::string& vehicle) const override {
    ++speed_reads_[vehicle];
    const auto it = std::find_if(cars_.begin(), cars_.end(), [&](const Car& c) { return c.id == vehicle; });
    if (it == cars_.end()) return std::nullopt;
    return it->speed_mps;
  }
  // `vehicle` must stop at `line_m` to let `foe` pass (a merge's stop line, as LibsumoTraffic reads it).
  void SetStopLine(const std::string& vehicle, const std::string& foe, double line_m) { stop_lines_[vehicle] = {foe, line_m}; }
  LeaderReading Leader(const std::string& vehicle, double range_m) const override {
    const Car& ego = *Find(vehicle);
    LeaderReading best;
    double best_gap = range_m;
    if (const auto line = stop_lines_.find(vehicle); line != stop_lines_.end() && line->second.second - ego.front_m <= best_gap) {
      best = {line->second.first, line->second.second - ego.front_m, true};
      best_gap = best.gap_m;
    }
    for (const Car& c : cars_) {
      const double gap = c.front_m - c.length_m - ego.front_m;
      if (c.id == vehicle || c.front_m <= ego.front_m || gap > best_gap) continue;
      best = {c.id, gap};
      best_gap = gap;
    }
    return best;
  }
  double Width(const std::string& vehicle) const override { return Find(vehicle)->width_m; }
  double Decel(const std::string& vehicle) const override { return types_.at(Find(vehicle)->type).limits.decel_mps2; }
  double DesiredSpeed(const std::string&) const override { return desired_speed_mps_; }
  void set_desired_speed(double v_mps) { desired_speed_mps_ = v_mps; }
  void SetModes(const std::string& vehicle, int speed_mode, int) override { Find(vehicle)->speed_mode = speed_mode; }
  void SetSpeed(const std::string& vehicle, double speed_mps) override { Find(vehicle)->commanded_mps = speed_mps; }

  void Advance() override {
    changes_.clear();
    time_s_ += 0.1;
    std::sort(cars_.begin(), cars_.end(), [](const Car& a, const Car& b) { return a.front_m > b.front_m; });  // front first
    for (std::size_t i = 0; i < cars_.size(); ++i) {
      Car& c = cars_[i];
      if (c.commanded_mps >= 0) c.speed_mps = c.commanded_mps;
      c.commanded_mps = -1;
      c.front_m += c.speed_mps * 0.1;
      if (i > 0 && c.front_m > cars_[i - 1].front_m - 0.1) {
        c.front_m = cars_[i - 1].front_m - 0.1;
        c.speed_mps = std::min(c.speed_mps, cars_[i - 1].speed_mps);
      }
    }
    for (auto it = cars_.begin(); it != cars_.end();) {
      if (it->front_m - it->length_m > length_m_) {
        changes_.arrived.push_back(it->id);
        it = cars_.erase(it);
      } else {
        ++it;
      }
    }
    for (const Car& p : pending_) {
      cars_.push_back(p);
      changes_.departed.push_back(p.id);
    }
    pending_.clear();
    for (const Car& follower : cars_) {
      const LeaderReading leader = Leader(follower.id, 1e9);
      if (!leader.id.empty() && leader.gap_m < 0) changes_.collisions.push_back({follower.id, leader.id, "collision"});
    }
  }
  void ReadChanges(StepChanges& out) const override { out = changes_; }

 private:
  std::vector<Car>::iterator Find(const std::string& id) {
    const auto it = std::find_if(cars_.begin(), cars_.end(), [&](const Car& c) { return c.id == id; });
    if (it == cars_.end()) throw InputError({"fake traffic", 0, "vehicle"}, "no vehicle '" + id + "'");
    return it;
  }
  std::vector<Car>::const_iterator Find(const std::string& id) const { return const_cast<FakeTraffic*>(this)->Find(id); }

  double length_m_, time_s_ = 0, desired_speed_mps_ = 20;
  std::map<std::string, std::pair<std::string, double>> stop_lines_;
  std::map<std::string, Type> types_;
  std::vector<Car> cars_, pending_;
  StepChanges changes_;
  mutable std::map<std::string, int> speed_reads_;
};

class ControllerCore : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::WriteIdmModel(dir_ / "idm.json", {20.0, 1.2, 2.0, 1.0, 1.5});
    testing::WriteRandomMlpModel(dir_ / "mlp.json", 5);
  }
  std::string Model(const char* name) const { return (dir_ / name).string(); }
  testing::TempDir dir_;
};

TEST_F(ControllerCore, AttachesModelTypesOnlyAndReleasesThemOnArrival) {
  FakeTraffic traffic(200);
  traffic.AddType("agent", Model("idm.json"));
  traffic.AddType("human", "");
  AgentController controller(traffic, {});
  std::vector<std::string> events;
  controller.set_event_callback([&](const ControllerEvent& e) {
    if (e.kind == ControllerEvent::Kind::kAttach) events.push_back(e.vehicle + " attach " + e.detail);
    if (e.kind == ControllerEvent::Kind::kDetach) events.push_back(e.vehicle + " detach " + e.detail);
  });
  traffic.Depart("a", "agent", 10, 15);
  traffic.Depart("h", "human", 40, 15);
  controller.Step();  // departures
  EXPECT_TRUE(controller.controls("a"));
  EXPECT_FALSE(controller.controls("h"));
  EXPECT_EQ(traffic.car("a").speed_mode, 0);  // the model alone (ControllerOptions' default)
  for (int step = 0; step < 300 && controller.num_controlled() > 0; ++step) controller.Step();
  EXPECT_EQ(controller.num_controlled(), 0u);
  const ControllerSummary& s = controller.summary();
  EXPECT_EQ(s.released_arrived, 1);
  EXPECT_EQ(s.vehicles_by_model.at(Model("idm.json")), 1);
  EXPECT_GT(s.agent_steps, 100);
  EXPECT_EQ(events, (std::vector<std::string>{"a attach " + Model("idm.json"), "a detach arrived"}));
}

TEST_F(ControllerCore, AVehicleThatVanishesIsReleasedAndTheOthersDriveOn) {
  FakeTraffic traffic(5000);
  traffic.AddType("agent", Model("idm.json"));
  AgentController controller(traffic, {});
  traffic.Depart("a", "agent", 10, 15);
  traffic.Depart("b", "agent", 100, 15);
  controller.Step();
  ASSERT_EQ(controller.num_controlled(), 2u);
  for (int step = 0; step < 10; ++step) controller.Step();
  traffic.Vanish("a");  // removed behind the controller's back
  for (int step = 0; step < 10; ++step) EXPECT_NO_THROW(controller.Step());
  EXPECT_FALSE(controller.controls("a"));
  EXPECT_TRUE(controller.controls("b"));
  EXPECT_EQ(controller.summary().released_vanished, 1);
}

// A model-driven leader's speed comes from the controller's own reading of this step: each controlled
// vehicle's speed is asked once per step, never again as somebody's leader.
TEST_F(ControllerCore, AControlledLeaderIsReadFromTheTable) {
  FakeTraffic traffic(5000);
  traffic.AddType("agent", Model("idm.json"));
  AgentController controller(traffic, {});
  traffic.Depart("lead", "agent", 60, 12);
  traffic.Depart("follower", "agent", 30, 14);
  controller.Step();
  std::map<std::string, features::CarFollowingObservation> seen;
  controller.set_step_callback([&](const ControlledStep& s) { seen[*s.vehicle] = s.observation; });
  constexpr int kSteps = 20;
  const int reads_before = traffic.speed_reads("lead");
  std::vector<double> gaps, rel_speeds;  // the state at the start of each step
  for (int step = 0; step < kSteps; ++step) {
    gaps.push_back(traffic.car("lead").front_m - traffic.car("lead").length_m - traffic.car("follower").front_m);
    rel_speeds.push_back(traffic.car("lead").speed_mps - traffic.car("follower").speed_mps);
    controller.Step();
    // Reported now: the previous step (its outcome is known), observed at that step's start.
    if (step > 0) {
      EXPECT_NEAR(seen["follower"].gap_m, gaps[step - 1], 1e-9);
      EXPECT_NEAR(seen["follower"].rel_speed_mps, rel_speeds[step - 1], 1e-9);
    }
  }
  EXPECT_EQ(traffic.speed_reads("lead") - reads_before, kSteps);
}

// A stop line (yielding at a merge) is a standing leader, whatever the speed of the car it yields to: the
// observation's relative speed is minus the car's own, and the IDM agent stops before the line.
TEST_F(ControllerCore, AStopLineIsAStandingLeader) {
  FakeTraffic traffic(5000);
  traffic.AddType("agent", Model("idm.json"));
  AgentController controller(traffic, {});
  traffic.Depart("ego", "agent", 100, 10);
  traffic.Depart("foe", "agent", 20, 20);  // behind: not a leader on the road
  controller.Step();
  traffic.SetStopLine("ego", "foe", 150);
  features::CarFollowingObservation first{};
  bool seen = false;
  controller.set_step_callback([&](const ControlledStep& s) {
    if (*s.vehicle == "ego" && !seen) first = s.observation, seen = true;
  });
  for (int step = 0; step < 300; ++step) controller.Step();
  ASSERT_TRUE(seen);
  EXPECT_NEAR(first.gap_m, 50.0 - 1.0, 1.0);  // one step of 10 m/s after the line was set
  EXPECT_NEAR(first.rel_speed_mps, -10.0, 0.5);  // leader speed 0, not the foe's 20 m/s
  EXPECT_LT(traffic.car("ego").speed_mps, 0.05);
  EXPECT_LE(traffic.car("ego").front_m, 150.0);
  EXPECT_GT(traffic.car("ego").front_m, 140.0);
}

// Commands stay within the vType's [-emergencyDecel, accel]; the clip is counted.
TEST_F(ControllerCore, CommandsAreBoundedByTheVehicleType) {
  FakeTraffic traffic(5000);
  traffic.AddType("agent", Model("idm.json"), /*accel=*/0.5, /*decel=*/2.0, /*emergency=*/3.0);
  traffic.AddType("wall", "");
  AgentController controller(traffic, {});
  traffic.Depart("wall", "wall", 40, 0);
  traffic.Depart("a", "agent", 20, 20);  // 15.5 m behind a standstill at 20 m/s: the IDM wants far more than 3 m/s^2
  traffic.Depart("free", "agent", 3000, 5);  // an open road at 5 m/s: the IDM wants about 1 m/s^2, more than 0.5
  controller.Step();
  std::vector<double> commanded;
  controller.set_step_callback([&](const ControlledStep& s) { commanded.push_back(s.commanded_accel_mps2); });
  for (int step = 0; step < 30; ++step) controller.Step();
  ASSERT_FALSE(commanded.empty());
  for (double a : commanded) {
    EXPECT_GE(a, -3.0 - 1e-9);
    EXPECT_LE(a, 0.5 + 1e-9);
  }
  EXPECT_NEAR(*std::min_element(commanded.begin(), commanded.end()), -3.0, 1e-9);
  EXPECT_NEAR(*std::max_element(commanded.begin(), commanded.end()), 0.5, 1e-9);
  EXPECT_GT(controller.summary().bounded_steps, 0);
}

// The same model in two vTypes, each car 60 m behind a standing car at 15 m/s: the envelope judges each by
// its vType's decel (1.5 m/s^2 needs 75 m to stop from 15 m/s, 4.5 m/s^2 needs 25 m), so the softer vType
// needs it more; the tallies per vType add up to the model's, and say which braking was assumed.
TEST_F(ControllerCore, EnvelopeInterventionsAreTalliedByVehicleTypeWithTheBrakingAssumed) {
  for (const bool emergency : {false, true}) {
    FakeTraffic traffic(5000);
    traffic.AddType("soft", Model("idm.json"), /*accel=*/2.6, /*decel=*/1.5);
    traffic.AddType("firm", Model("idm.json"), /*accel=*/2.6, /*decel=*/4.5);
    traffic.AddType("wall", "");
    ControllerOptions options;
    options.envelope_margin_m = 0.5;
    options.envelope_assumes_emergency = emergency;
    AgentController controller(traffic, options);
    for (const auto& [car, type, front_m] : {std::tuple{"s1", "soft", 0.0}, {"s2", "soft", 1000.0}, {"f1", "firm", 2000.0}}) {
      traffic.Depart(std::string(car) + "-wall", "wall", front_m + 60 + 4.5, 0);
      traffic.Depart(car, type, front_m, 15);
    }
    for (int step = 0; step < 200; ++step) controller.Step();
    const ControllerSummary& s = controller.summary();
    const std::map<std::string, TypeTally>& by_type = s.by_model_and_type.at(Model("idm.json"));
    ASSERT_EQ(by_type.size(), 2u);
    const TypeTally &soft = by_type.at("soft"), &firm = by_type.at("firm");
    EXPECT_EQ(soft.envelope_braking_mps2, emergency ? 9.0 : 1.5);
    EXPECT_EQ(firm.envelope_braking_mps2, emergency ? 9.0 : 4.5);
    EXPECT_EQ(soft.agent_steps + firm.agent_steps, s.agent_steps_by_model.at(Model("idm.json")));
    EXPECT_EQ(soft.interventions + firm.interventions, s.interventions_by_model.at(Model("idm.json")));
    EXPECT_EQ(soft.agent_steps, 2 * firm.agent_steps);  // two soft cars, one firm, all driving throughout
    if (!emergency) {
      EXPECT_GT(soft.interventions, 2 * firm.interventions) << soft.interventions << " vs " << firm.interventions;
    } else {
      EXPECT_EQ(soft.interventions, 2 * firm.interventions);  // the same braking assumed: alike
    }
  }
}

// With no leader within 60 m a BC car is driven by IDM's free-road term with its vType's accel and the
// traffic's desired speed, a = accel [1 - (v / v_des)^4], while its agent observes on; with a leader, or
// with the law off, the model drives; an IDM car keeps its own free-road term.
TEST_F(ControllerCore, WithNoLeaderInRangeTheFreeRoadLawDrivesLearnedModels) {
  for (const bool law : {true, false}) {
    SCOPED_TRACE(law ? "law" : "model");
    FakeTraffic traffic(5000);
    traffic.set_desired_speed(20);
    traffic.AddType("bc", Model("mlp.json"), /*accel=*/1.5);
    traffic.AddType("idm", Model("idm.json"), /*accel=*/1.5);
    ControllerOptions options;
    options.free_road_law = law;
    AgentController controller(traffic, options);
    traffic.Depart("free", "bc", 3000, 10);
    traffic.Depart("behind", "bc", 2950, 10);  // 45.5 m behind "free": car following
    traffic.Depart("idm", "idm", 1000, 10);
    controller.Step();
    std::map<std::string, std::vector<ControlledStep>> steps;
    controller.set_step_callback([&](const ControlledStep& s) { steps[*s.vehicle].push_back(s); });
    for (int step = 0; step < 20; ++step) controller.Step();
    for (const ControlledStep& s : steps["free"]) {
      EXPECT_EQ(s.free_road, law);
      EXPECT_TRUE(s.leader->empty());
      // The speed at the start of the step is the previous step's end.
      const double v0 = s.speed_mps - s.commanded_accel_mps2 * 0.1;
      if (law) {
        EXPECT_NEAR(s.commanded_accel_mps2, 1.5 * (1 - std::pow(v0 / 20, 4)), 1e-9);
      }
    }
    for (const ControlledStep& s : steps["behind"]) EXPECT_FALSE(s.free_road);
    for (const ControlledStep& s : steps["idm"]) EXPECT_FALSE(s.free_road);
    const ControllerSummary& summary = controller.summary();
    EXPECT_EQ(summary.free_road_steps_by_model.at(Model("mlp.json")), law ? static_cast<long>(steps["free"].size()) : 0);
    EXPECT_EQ(summary.free_road_steps_by_model.at(Model("idm.json")), 0);
  }
}

// The car-following steps outside the training support are counted per model; steps of the free-road law,
// without a leader within 60 m, and models without a recorded support count nothing. With the
// outside-support law, those steps (and only those) are driven by IDM behind the leader with the vType's
// parameters: a = accel [1 - (v / v_des)^4 - (s* / s)^2], s* = minGap + v tau - v dv / (2 sqrt(accel decel));
// a model file without a support is then refused, naming the field.
TEST_F(ControllerCore, CountsTheCarFollowingStepsOutsideTheTrainingSupport) {
  testing::WriteSupportedModel(Model("mlp.json"), dir_ / "supported.json", 5.0, 30.0);
  for (const bool law : {false, true}) {
    SCOPED_TRACE(law ? "law" : "model");
    FakeTraffic traffic(5000);
    traffic.set_desired_speed(20);
    traffic.AddType("bc", Model("supported.json"), /*accel=*/1.0, /*decel=*/4.5, /*emergency=*/9.0, /*tau=*/1.0);
    if (!law) traffic.AddType("plain", Model("mlp.json"), /*accel=*/1.0);
    traffic.AddType("human", "");
    ControllerOptions options;
    options.outside_support_law = law;
    AgentController controller(traffic, options);
    traffic.Depart("slow_lead", "human", 1030, 2);
    traffic.Depart("slow", "bc", 1000, 2);  // below the support's speed for all 10 steps (at most 1 m/s^2)
    traffic.Depart("fast_lead", "human", 2030, 12);
    traffic.Depart("fast", "bc", 2000, 12);  // inside
    traffic.Depart("free", "bc", 4000, 2);   // no leader: the free-road law drives
    if (!law) traffic.Depart("plain", "plain", 500, 2);
    controller.Step();
    std::map<std::string, std::vector<ControlledStep>> steps;
    controller.set_step_callback([&](const ControlledStep& s) { steps[*s.vehicle].push_back(s); });
    for (int step = 0; step < 10; ++step) controller.Step();
    const long slow = static_cast<long>(steps["slow"].size()), fast = static_cast<long>(steps["fast"].size());
    ASSERT_GT(slow, 5);
    const ControllerSummary& summary = controller.summary();
    const SupportTally& t = summary.support_by_model.at(Model("supported.json"));
    EXPECT_TRUE(t.known);
    EXPECT_EQ(t.steps, slow + fast);
    EXPECT_EQ(t.outside, slow);
    EXPECT_EQ(t.below[3], slow);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(t.below[k] + t.above[k], 0) << k;
    EXPECT_EQ(t.above[3], 0);
    EXPECT_NEAR(t.outside_share(), 0.5, 1e-12);
    EXPECT_EQ(t.law_steps, law ? slow : 0);
    for (const ControlledStep& s : steps["slow"]) {
      EXPECT_EQ(s.outside_support, law);
      if (!law) continue;
      const features::CarFollowingObservation& o = s.observation;
      const double v = o.speed_mps, s_star = 2.5 + v * 1.0 - v * o.rel_speed_mps / (2 * std::sqrt(1.0 * 4.5));
      EXPECT_NEAR(s.commanded_accel_mps2, std::max(0.0 - v / 0.1, 1.0 * (1 - std::pow(v / 20, 4) - std::pow(s_star / o.gap_m, 2))), 1e-9);
    }
    for (const ControlledStep& s : steps["fast"]) EXPECT_FALSE(s.outside_support);
    for (const ControlledStep& s : steps["free"]) EXPECT_FALSE(s.outside_support);
    if (!law) {
      const SupportTally& plain = summary.support_by_model.at(Model("mlp.json"));
      EXPECT_FALSE(plain.known);
      EXPECT_EQ(plain.steps, 0);
    }
  }
  FakeTraffic traffic(5000);
  traffic.AddType("plain", Model("mlp.json"));
  ControllerOptions options;
  options.outside_support_law = true;
  try {
    AgentController controller(traffic, options);
    FAIL() << "a model without a recorded support was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("discretisation.support"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("plain"));
  }
}

// Beyond the model's 60 m the free-road law still sees a slower leader, as far as twice IDM's desired gap
// behind a standing car, and is then IDM with the vType's own accel, decel, minGap and tau and the
// traffic's desired speed: a = accel [1 - (v / v_des)^4 - (s* / s)^2], s* = minGap + v tau + v (v - v_l) /
// (2 sqrt(accel decel)). So it slows for traffic ahead instead of handing the model a queue at 60 m. A
// leader farther ahead than that is not read, and the free-road term drives.
TEST_F(ControllerCore, BeyondTheModelsRangeTheFreeRoadLawIsIdmWithTheVehiclesOwnParameters) {
  FakeTraffic traffic(10000);
  traffic.set_desired_speed(25);
  constexpr double kAccel = 1.5, kDecel = 2.0, kTau = 1.4, kMinGap = 2.5;  // FakeTraffic's minGap
  traffic.AddType("bc", Model("mlp.json"), kAccel, kDecel, 9.0, kTau);
  traffic.AddType("slow", "");
  AgentController controller(traffic, ControllerOptions{});
  // The law looks 2 (2.5 + 20 * 1.4 + 20^2 / (2 sqrt(3))) = 292 m ahead at 20 m/s.
  traffic.Depart("follower", "bc", 1000, 20);
  traffic.Depart("slow", "slow", 1000 + 4.5 + 150, 5);
  traffic.Depart("alone", "bc", 5000, 20);
  traffic.Depart("far", "slow", 5000 + 4.5 + 400, 5);
  controller.Step();
  std::map<std::string, std::vector<ControlledStep>> steps;
  controller.set_step_callback([&](const ControlledStep& s) { steps[*s.vehicle].push_back(s); });
  for (int step = 0; step < 10; ++step) controller.Step();
  ASSERT_EQ(steps["follower"].size(), 9u);  // a step is reported when the next reads its outcome
  for (const ControlledStep& s : steps["follower"]) {
    EXPECT_TRUE(s.free_road);
    EXPECT_EQ(*s.leader, "slow");
    const double v = s.speed_mps - s.commanded_accel_mps2 * 0.1;  // at the step's start
    EXPECT_LT(s.commanded_accel_mps2, kAccel * (1 - std::pow(v / 25, 4)) - 0.1);  // slowing for the car ahead
  }
  // The first step, from the departure state: gap 150 m, v = 20 m/s, leader 5 m/s.
  const double s_star = kMinGap + 20 * kTau + 20 * 15 / (2 * std::sqrt(kAccel * kDecel));
  EXPECT_NEAR(steps["follower"][0].commanded_accel_mps2, kAccel * (1 - std::pow(20.0 / 25, 4) - std::pow(s_star / 150, 2)), 1e-9);
  for (const ControlledStep& s : steps["alone"]) {
    EXPECT_TRUE(s.free_road);
    EXPECT_TRUE(s.leader->empty());  // 400 m ahead: beyond 2 s* below 23 m/s
    const double v = s.speed_mps - s.commanded_accel_mps2 * 0.1;
    EXPECT_NEAR(s.commanded_accel_mps2, kAccel * (1 - std::pow(v / 25, 4)), 1e-9);
  }
}

// A contact lasts several steps and is counted once, as one involving a controlled vehicle.
TEST_F(ControllerCore, AContactIsCountedOnceWhileItLasts) {
  FakeTraffic traffic(5000);
  // Braking at most 1 m/s^2 (the controller's bound is max(decel, emergencyDecel)), it needs 112 m to stop
  // from 15 m/s: it strikes the standing vehicle 15.5 m ahead.
  traffic.AddType("agent", Model("idm.json"), 2.6, /*decel=*/1.0, /*emergency=*/1.0);
  traffic.AddType("wall", "");
  AgentController controller(traffic, {});
  traffic.Depart("wall", "wall", 40, 0);
  traffic.Depart("a", "agent", 20, 15);
  controller.Step();
  int contacts = 0;
  controller.set_contact_callback([&](const Contact& c) {
    ++contacts;
    EXPECT_EQ(c.striker.vehicle, "a");
    EXPECT_TRUE(c.striker.controlled);
    EXPECT_EQ(c.struck.model, "sumo:wall");
    EXPECT_EQ(c.contact_class, ContactClass::kPrimary);  // the wall was its leader from 15.5 m on
    EXPECT_DOUBLE_EQ(c.striker.leader_entry_gap_m, 15.5);
  });
  for (int step = 0; step < 60; ++step) controller.Step();
  EXPECT_EQ(contacts, 1);
  EXPECT_EQ(controller.summary().primary_contacts, 1);
  EXPECT_EQ(controller.summary().collisions, 1);
  EXPECT_EQ(controller.summary().controlled_collisions, 1);
}

// A vehicle that comes in ahead inside the agent's minGap (a merge) and is struck: a cut-in, not the
// agent's car following, whatever the agent does afterwards.
TEST_F(ControllerCore, AContactWithALeaderThatCameInInsideTheMinGapIsACutIn) {
  FakeTraffic traffic(5000);
  traffic.AddType("agent", Model("idm.json"), 2.6, /*decel=*/1.0, /*emergency=*/1.0);
  traffic.AddType("merger", "");
  AgentController controller(traffic, {});
  traffic.Depart("a", "agent", 20, 10);
  controller.Step();
  controller.Step();
  // 2 m ahead of a's front now; a's step into the merger's departure leaves about 1 m (minGap 2.5 m).
  traffic.Depart("m", "merger", traffic.car("a").front_m + 4.5 + 2.0, 6);
  std::vector<Contact> contacts;
  controller.set_contact_callback([&](const Contact& c) { contacts.push_back(c); });
  for (int step = 0; step < 30; ++step) controller.Step();
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_EQ(contacts[0].contact_class, ContactClass::kCutIn);
  EXPECT_EQ(contacts[0].striker.leader, "m");
  EXPECT_GT(contacts[0].striker.leader_entry_gap_m, 0.5);
  EXPECT_LT(contacts[0].striker.leader_entry_gap_m, 1.5);
  EXPECT_EQ(controller.summary().cut_in_contacts, 1);
  EXPECT_EQ(controller.summary().primary_contacts, 0);
}

// A vehicle that comes in so close that the contact happens in the same step, before the agent ever saw it
// as its leader: a cut-in.
TEST_F(ControllerCore, AContactWithAVehicleThatWasNotYetTheLeaderIsACutIn) {
  FakeTraffic traffic(5000);
  traffic.AddType("agent", Model("idm.json"));
  traffic.AddType("merger", "");
  AgentController controller(traffic, {});
  traffic.Depart("a", "agent", 20, 10);
  controller.Step();
  controller.Step();
  traffic.Depart("m", "merger", traffic.car("a").front_m + 4.5 + 0.2, 0);  // a moves about 1 m in that step
  std::vector<Contact> contacts;
  controller.set_contact_callback([&](const Contact& c) { contacts.push_back(c); });
  controller.Step();
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_EQ(contacts[0].contact_class, ContactClass::kCutIn);
  EXPECT_EQ(contacts[0].striker.leader, "");
}

// All agents of a model are observed together (models::FleetObserver: one matrix product per layer); each
// vehicle's action distribution equals that of its own agent stepped alone on the same observations.
TEST_F(ControllerCore, TheFleetPathEqualsOneAgentAtATime) {
  FakeTraffic traffic(5000);
  traffic.AddType("agent", Model("mlp.json"));
  AgentController controller(traffic, {});
  for (int k = 0; k < 6; ++k) traffic.Depart("v" + std::to_string(k), "agent", 30.0 * k, 10.0 + k);
  controller.Step();
  const model_io::AgentFactory factory(model_io::ReadModelFile(Model("mlp.json")), "mlp.json");
  std::map<std::string, std::unique_ptr<models::DriverAgent>> alone;
  long compared = 0;
  controller.set_step_callback([&](const ControlledStep& s) {
    auto& agent = alone[*s.vehicle];
    if (!agent) agent = factory.Make();
    agent->Observe(s.observation);
    const Eigen::VectorXd& fleet = s.agent->ActionProbabilities();
    const Eigen::VectorXd& single = agent->ActionProbabilities();
    ASSERT_EQ(fleet.size(), single.size());
    EXPECT_LT((fleet - single).cwiseAbs().maxCoeff(), 1e-12) << *s.vehicle << " at " << s.time_s;
    ++compared;
  });
  for (int step = 0; step < 50; ++step) controller.Step();
  EXPECT_EQ(compared, 6 * 49);
}

// The audit judges each driver's realised next speed against v'_safe of the step's readings. With a
// standing leader at gap g the closed form is v'_safe = b (sqrt(dt^2 + 2 (g - margin) / b) - dt).
TEST(EnvelopeAudit, CountsTheDriversWhoseOwnNextSpeedIsAboveTheSafeSpeed) {
  constexpr double kMargin_m = 0.5, kDt_s = 0.1, kDecel = 4.5;
  FakeTraffic traffic(5000);
  traffic.AddType("car", "", 2.6, kDecel, 9.0);
  traffic.Depart("wall", "car", 1000, 0);
  traffic.Depart("fast", "car", 1000 - 4.5 - 10, 15);  // 10 m behind the standing car
  traffic.Depart("slow", "car", 1000 - 4.5 - 10 - 4.5 - 30, 12);  // 30 m behind "fast"
  traffic.Depart("free", "car", 100, 15);           // nothing within its lookahead
  traffic.Depart("gone", "car", 50, 15);
  traffic.Advance();
  const double safe_mps = kDecel * (std::sqrt(kDt_s * kDt_s + 2 * (10 - kMargin_m) / kDecel) - kDt_s);
  ASSERT_LT(safe_mps, 15);
  EnvelopeAudit audit(kMargin_m, kDt_s, false);
  audit.Before(traffic, [](const std::string& id) { return id == "fast"; });
  // "fast" brakes to just above its safe speed, "slow" (behind a car going 15 m/s - 1e-6 above it) keeps
  // its speed, which is safe; "gone" leaves before the step ends.
  traffic.SetSpeed("fast", safe_mps + 1e-6);
  traffic.SetSpeed("wall", 0);
  traffic.Vanish("gone");
  traffic.Advance();
  audit.After(traffic);
  EXPECT_EQ(audit.controlled().vehicle_steps, 1);
  EXPECT_EQ(audit.controlled().above, 1);
  EXPECT_EQ(audit.sumo().vehicle_steps, 3);  // wall, slow, free
  EXPECT_EQ(audit.sumo().above, 0);
  // Just within the condition, the same driver is not counted.
  audit.Before(traffic, [](const std::string& id) { return id == "fast"; });
  const double gap_m = traffic.car("wall").front_m - 4.5 - traffic.car("fast").front_m;
  traffic.SetSpeed("fast", kDecel * (std::sqrt(kDt_s * kDt_s + 2 * (gap_m - kMargin_m) / kDecel) - kDt_s) - 1e-6);
  traffic.Advance();
  audit.After(traffic);
  EXPECT_EQ(audit.controlled().vehicle_steps, 2);
  EXPECT_EQ(audit.controlled().above, 1);
  EXPECT_DOUBLE_EQ(audit.controlled().share(), 0.5);
}

}  // namespace
}  // namespace aida::sumo
