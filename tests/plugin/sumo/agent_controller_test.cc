// The controller against SUMO itself: SUMO's built-in IDM is the oracle for our IDM agent driving through
// setSpeed (DESIGN.md sec. 6), plus agent lifetime, start-up validation, collision counting and seeding.
#include "sumo/agent_controller.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <fmt/core.h>
#include <libsumo/libsumo.h>

#include <cmath>
#include <fstream>
#include <optional>
#include <tuple>

#include "core/atomic_file.h"
#include "core/error.h"
#include "sumo/straight_network.h"
#include "sumo/netconvert.h"
#include "sumo/sumo_session.h"
#include "test_util/model_files.h"
#include "test_util/synthetic_road.h"

namespace aida::sumo {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// vTypes: a scripted lead, SUMO's IDM and the same IDM as our agent (parameters as in `kIdm`).
constexpr models::IdmParameters kIdm{20.0, 1.2, 2.0, 1.0, 1.5};

std::string VTypes(const std::string& agent_model) {
  return fmt::format(
      "  <vType id=\"lead\" length=\"5\" width=\"1.8\" minGap=\"2\" maxSpeed=\"30\" accel=\"3\" decel=\"9\" emergencyDecel=\"9\" sigma=\"0\" speedDev=\"0\"/>\n"
      "  <vType id=\"sumo_idm\" carFollowModel=\"IDM\" length=\"4.5\" width=\"1.8\" minGap=\"{2}\" maxSpeed=\"{0}\" accel=\"{3}\" decel=\"{4}\" "
      "emergencyDecel=\"9\" tau=\"{1}\" sigma=\"0\" speedDev=\"0\"/>\n"
      "  <vType id=\"agent\" length=\"4.5\" width=\"1.8\" minGap=\"{2}\" maxSpeed=\"{0}\" accel=\"{3}\" decel=\"{4}\" emergencyDecel=\"9\" "
      "tau=\"{1}\" sigma=\"0\" speedDev=\"0\">\n    <param key=\"aida.model\" value=\"{5}\"/>\n  </vType>\n",
      kIdm.desired_speed_mps, kIdm.time_headway_s, kIdm.min_gap_m, kIdm.max_accel_mps2, kIdm.comfort_decel_mps2, agent_model);
}

// Pairs of (lead, follower) on separate roads: lead front bumper at 60 m, follower at 30 m, both 12 m/s.
void WriteRoutes(const fs::path& path, const std::string& agent_model, const std::vector<std::string>& follower_types) {
  std::ofstream f(path);
  f << "<routes>\n" << VTypes(agent_model);
  for (std::size_t k = 0; k < follower_types.size(); ++k) f << fmt::format("  <route id=\"r{0}\" edges=\"road{0}\"/>\n", k);
  for (std::size_t k = 0; k < follower_types.size(); ++k) {
    f << fmt::format("  <vehicle id=\"lead{0}\" type=\"lead\" route=\"r{0}\" depart=\"0\" departPos=\"60\" departSpeed=\"12\"/>\n", k);
    f << fmt::format("  <vehicle id=\"f{0}\" type=\"{1}\" route=\"r{0}\" depart=\"0\" departPos=\"30\" departSpeed=\"12\" insertionChecks=\"none\"/>\n", k,
                     follower_types[k]);
  }
  f << "</routes>\n";
}

std::vector<std::string> Arguments(const fs::path& net, const fs::path& routes, int seed = 0) {
  std::vector<std::string> a = PinnedSumoOptions(seed);
  a.insert(a.end(), {"-n", net.string(), "-r", routes.string()});
  return a;
}

class SumoController : public ::testing::Test {
 protected:
  void SetUp() override {
    net_ = BuildStraightNetwork(dir_.path(), {4, 1, 3000.0, 30.0, 50.0});
    testing::WriteIdmModel(dir_ / "idm.json", kIdm);
  }
  // Sets the speed of every lead present to `speed(t)` (speed mode 0: exactly that speed).
  static void DriveLeads(double t, const std::function<double(double)>& speed) {
    for (const std::string& id : libsumo::Vehicle::getIDList()) {
      if (id.rfind("lead", 0) != 0) continue;
      libsumo::Vehicle::setSpeedMode(id, 0);
      libsumo::Vehicle::setSpeed(id, speed(t));
    }
  }
  testing::TempDir dir_;
  fs::path net_;
};

// The oracle: the same IDM, once SUMO's and once our agent through setSpeed, behind identical leads.
TEST_F(SumoController, IdmAgentReproducesSumosBuiltInIdm) {
  WriteRoutes(dir_ / "r.rou.xml", (dir_ / "idm.json").string(), {"sumo_idm", "agent"});
  SumoSession session(Arguments(net_, dir_ / "r.rou.xml"));
  session.Step();  // departures
  AgentController controller(session.traffic(), {});  // attaches the vehicles already driving
  ASSERT_TRUE(controller.controls("f1"));
  ASSERT_FALSE(controller.controls("f0"));
  double max_diff_m = 0, min_gap_m = 1e9;
  const auto lead_speed = [](double t) { return 12.0 + 1.5 * std::sin(0.2 * t) - (t > 30 && t < 40 ? 0.1 * (t - 30) : 0.0); };
  for (int step = 0; step < 600; ++step) {
    DriveLeads(session.time_s(), lead_speed);
    controller.Step();
    max_diff_m = std::max(max_diff_m, std::abs(libsumo::Vehicle::getLanePosition("f0") - libsumo::Vehicle::getLanePosition("f1")));
    min_gap_m = std::min(min_gap_m, libsumo::Vehicle::getLeader("f1", 100).second + kIdm.min_gap_m);
  }
  EXPECT_LT(max_diff_m, 1e-3);
  RecordProperty("max_position_difference_m", std::to_string(max_diff_m));
  std::printf("max position difference SUMO IDM vs IDM agent over 60 s: %.3g m, min gap %.2f m\n", max_diff_m, min_gap_m);
  EXPECT_GT(min_gap_m, 5.0);  // a real car-following run, not free flow
  EXPECT_LT(min_gap_m, 30.0);
  EXPECT_EQ(controller.summary().agent_steps, 599);  // the last step is reported when a next one reads it
  EXPECT_EQ(controller.summary().clipped_steps, 0);
}

// Replaces the value of a pinned option.
void SetOption(std::vector<std::string>& args, const std::string& option, const std::string& value) {
  args[std::find(args.begin(), args.end(), option) - args.begin() + 1] = value;
}

TEST_F(SumoController, AgentsAreReleasedOnArrivalAndRemoval) {
  WriteRoutes(dir_ / "r.rou.xml", (dir_ / "idm.json").string(), {"agent", "agent"});
  SumoSession session(Arguments(net_, dir_ / "r.rou.xml"));
  AgentController controller(session.traffic(), {});
  for (int step = 0; step < 2000; ++step) {
    if (step == 20) libsumo::Vehicle::remove("f1");  // behind the controller's back
    DriveLeads(session.time_s(), [](double) { return 25.0; });
    controller.Step();
  }
  const ControllerSummary& s = controller.summary();
  EXPECT_EQ(s.vehicles_by_model.at((dir_ / "idm.json").string()), 2);
  EXPECT_EQ(s.released_arrived + s.released_vanished, 2);  // f0 reached the end of its road, f1 was removed
  EXPECT_EQ(controller.num_controlled(), 0u);
  EXPECT_EQ(libsumo::Vehicle::getIDCount(), 0);
}

// An IDM that barely brakes (tiny a_max, huge b) runs into a lead that stops.
class BlindFollower : public SumoController {
 protected:
  void SetUp() override {
    SumoController::SetUp();
    testing::WriteIdmModel(dir_ / "blind.json", {40.0, 0.0, 0.0, 0.01, 1e6});
    WriteRoutes(dir_ / "r.rou.xml", (dir_ / "blind.json").string(), {"agent"});
  }
  static void StopLeadAfter1s(double t) { DriveLeads(t, [](double time_s) { return time_s < 1 ? 12.0 : 0.0; }); }
};

TEST_F(BlindFollower, TeleportedVehicleReleasesItsAgent) {
  std::vector<std::string> args = Arguments(net_, dir_ / "r.rou.xml");
  SetOption(args, "--collision.action", "teleport");
  SumoSession session(args);
  AgentController controller(session.traffic(), {});
  for (int step = 0; step < 300; ++step) {
    StopLeadAfter1s(session.time_s());
    controller.Step();
  }
  EXPECT_EQ(controller.summary().released_teleported, 1);
  EXPECT_FALSE(controller.controls("f0") && controller.summary().vehicles_by_model.begin()->second == 1);
}

TEST_F(SumoController, BadModelFailsAtStartNamingTypeAndFile) {
  WriteRoutes(dir_ / "r.rou.xml", (dir_ / "missing.json").string(), {"agent"});
  {
    SumoSession session(Arguments(net_, dir_ / "r.rou.xml"));
    try {
      AgentController controller(session.traffic(), {});
      FAIL() << "a missing model was accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("vType 'agent'"));
      EXPECT_THAT(e.what(), HasSubstr("missing.json"));
    }
  }
  // A model for other features (the file says so) is refused as well.
  std::string text = ReadWholeFile(dir_ / "idm.json");
  text.replace(text.find("tau_inv_per_s"), 13, "time_gap_s");
  WriteFileAtomically(dir_ / "other.json", [&](std::ostream& os) { os << text; });
  WriteRoutes(dir_ / "r.rou.xml", (dir_ / "other.json").string(), {"agent"});
  SumoSession session(Arguments(net_, dir_ / "r.rou.xml"));
  EXPECT_THROW(
      {
        try {
          AgentController controller(session.traffic(), {});
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), HasSubstr("features differ"));
          throw;
        }
      },
      InputError);
}

// One contact, counted once although the boxes overlap for many steps (--collision.action warn).
TEST_F(BlindFollower, ScriptedCollisionIsCountedOnce) {
  SumoSession session(Arguments(net_, dir_ / "r.rou.xml"));
  AgentController controller(session.traffic(), {});
  int overlapping_steps = 0;
  for (int step = 0; step < 200; ++step) {
    StopLeadAfter1s(session.time_s());
    controller.Step();
    overlapping_steps += libsumo::Simulation::getCollisions().size() > 0;
  }
  EXPECT_GT(overlapping_steps, 1);
  EXPECT_EQ(controller.summary().collisions, 1);
  EXPECT_EQ(controller.summary().controlled_collisions, 1);
}

// The same blind follower with the envelope on: it never reaches the lead, and only steps near the crash are
// touched (the follower cruises unchanged for a while first).
TEST_F(BlindFollower, EnvelopeAvoidsTheContactWithTheLeastIntervention) {
  SumoSession session(Arguments(net_, dir_ / "r.rou.xml"));
  ControllerOptions o;
  o.envelope_margin_m = 0.5;
  AgentController controller(session.traffic(), o);
  long interventions = 0;
  controller.set_event_callback([&](const ControllerEvent& e) { interventions += e.kind == ControllerEvent::Kind::kIntervention; });
  std::vector<ControlledStep> steps;
  controller.set_step_callback([&](const ControlledStep& s) { steps.push_back(s); });
  double min_gap_m = 1e9;
  for (int step = 0; step < 200; ++step) {
    StopLeadAfter1s(session.time_s());
    controller.Step();
    if (step > 0) min_gap_m = std::min(min_gap_m, libsumo::Vehicle::getLeader("f0", 100).second + 2.0);
  }
  const ControllerSummary& s = controller.summary();
  EXPECT_EQ(s.collisions, 0);
  EXPECT_GT(min_gap_m, 0.0);
  EXPECT_GT(interventions, 0);
  EXPECT_EQ(s.interventions_by_model.at((dir_ / "blind.json").string()), interventions);
  ASSERT_FALSE(steps.empty());
  // The commands SUMO got are the envelope's where it intervened and the model's elsewhere.
  for (const ControlledStep& c : steps) {
    if (!c.intervened) {
      EXPECT_NEAR(c.commanded_accel_mps2, std::max(c.sampled_accel_mps2, -c.observation.speed_mps / 0.1), 1e-9);
    }
    EXPECT_GE(c.commanded_accel_mps2, -9.0 - 1e-9);  // never beyond the vType's emergencyDecel
  }
}

// A model car that brakes at its emergencyDecel (an IDM whose v0 is far below its speed: the rule asks for
// -255 m/s^2, bounded to -9) in front of a SUMO driver that can brake at 1.5 m/s^2 only: the SUMO driver
// strikes it, a secondary contact; the model's command is clipped to the vType (counted).
TEST_F(SumoController, HardBrakingModelCarCausesASecondaryContact) {
  testing::WriteIdmModel(dir_ / "brake.json", {3.0, 1.0, 2.0, 1.0, 1.5});
  std::ofstream f(dir_ / "r.rou.xml");
  f << "<routes>\n" << VTypes((dir_ / "brake.json").string())
    << "  <vType id=\"weak\" length=\"4.5\" width=\"1.8\" minGap=\"2\" maxSpeed=\"30\" accel=\"2\" decel=\"1.5\" emergencyDecel=\"1.5\" "
       "sigma=\"0\" speedDev=\"0\"/>\n"
    << "  <route id=\"r0\" edges=\"road0\"/>\n"
    << "  <vehicle id=\"m\" type=\"agent\" route=\"r0\" depart=\"0\" departPos=\"60\" departSpeed=\"12\"/>\n"
    << "  <vehicle id=\"s\" type=\"weak\" route=\"r0\" depart=\"0\" departPos=\"45\" departSpeed=\"12\" insertionChecks=\"none\"/>\n"
    << "</routes>\n";
  f.close();
  SumoSession session(Arguments(net_, dir_ / "r.rou.xml"));
  AgentController controller(session.traffic(), {});
  std::vector<Contact> contacts;
  double struck_min_realised_mps2 = 0;  // the history is the live one: read it in the callback
  controller.set_contact_callback([&](const Contact& c) {
    contacts.push_back(c);
    struck_min_realised_mps2 = c.struck.history->min_realised_mps2();
  });
  for (int step = 0; step < 100; ++step) controller.Step();
  ASSERT_EQ(contacts.size(), 1u);
  const Contact& c = contacts[0];
  EXPECT_EQ(c.contact_class, ContactClass::kSecondary);
  EXPECT_EQ(c.striker.vehicle, "s");
  EXPECT_EQ(c.striker.model, "sumo:weak");
  EXPECT_EQ(c.struck.model, "brake");
  EXPECT_GT(c.closing_speed_mps(), 0.0);
  EXPECT_NEAR(struck_min_realised_mps2, -9.0, 1e-3);
  EXPECT_GT(controller.summary().bounded_steps, 0);
  EXPECT_EQ(controller.summary().secondary_contacts, 1);
  EXPECT_EQ(controller.summary().primary_contacts, 0);
}

// The blind follower's contact is its own: primary, with its last commands in the record.
TEST_F(BlindFollower, RunningIntoTheLeadIsAPrimaryContact) {
  SumoSession session(Arguments(net_, dir_ / "r.rou.xml"));
  AgentController controller(session.traffic(), {});
  std::vector<Contact> contacts;
  std::string row;
  controller.set_contact_callback([&](const Contact& c) {
    contacts.push_back(c);
    row = ContactCsvRow(c);
  });
  for (int step = 0; step < 200; ++step) {
    StopLeadAfter1s(session.time_s());
    controller.Step();
  }
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_EQ(contacts[0].contact_class, ContactClass::kPrimary);
  EXPECT_EQ(contacts[0].striker.vehicle, "f0");
  EXPECT_EQ(contacts[0].struck.model, "sumo:lead");
  EXPECT_TRUE(contacts[0].striker.controlled);
  EXPECT_THAT(row, HasSubstr(",primary,collision,f0,blind,lead0,sumo:lead,"));
}

// Positions of a stochastic policy's vehicles after 300 steps.
std::vector<double> RunStochastic(const fs::path& net, const fs::path& routes, std::uint64_t seed) {
  SumoSession session(Arguments(net, routes));
  ControllerOptions o;
  o.seed = seed;
  AgentController controller(session.traffic(), o);
  std::vector<double> positions;
  for (int step = 0; step < 300; ++step) {
    for (const std::string& id : libsumo::Vehicle::getIDList()) {
      if (id.rfind("lead", 0) == 0) libsumo::Vehicle::setSpeed(id, 12.0);
    }
    controller.Step();
  }
  for (const char* id : {"f0", "f1", "f2"}) positions.push_back(libsumo::Vehicle::getLanePosition(id));
  return positions;
}

TEST_F(SumoController, SameSeedGivesIdenticalOutputs) {
  testing::WriteRandomMlpModel(dir_ / "mlp.json", 4);
  WriteRoutes(dir_ / "r.rou.xml", (dir_ / "mlp.json").string(), {"agent", "agent", "agent"});
  const std::vector<double> a = RunStochastic(net_, dir_ / "r.rou.xml", 7), b = RunStochastic(net_, dir_ / "r.rou.xml", 7),
                            c = RunStochastic(net_, dir_ / "r.rou.xml", 8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_NE(a[0], a[1]);  // each vehicle has its own stream
}

// A leader whose rear is still on the previous edge, 1 m ahead of a follower whose minGap is 2.5 m: the
// bridge reads the bumper gap the positions give. (Here SUMO's getLeader reports -1.4 m, within 0.1 m of the
// truth; at the merging scenario's lane merge it reported 0 for a true -1.0 m, which read back as the minGap
// made a car run into its leader under the envelope: the positions are the bridge's fallback there.)
TEST(LibsumoTraffic, ALeaderInsideTheMinGapAcrossAnEdgeBoundaryIsReadAtItsTrueGap) {
  testing::TempDir dir;
  const StraightNetworkSpec spec{1, 1, 300.0, 30.0, 50.0, 100.0};
  const fs::path net = BuildStraightNetwork(dir.path(), spec);
  {
    std::ofstream f(dir / "r.rou.xml");
    f << "<routes>\n"
         "  <vType id=\"car\" length=\"5\" width=\"1.8\" minGap=\"2.5\" sigma=\"0\" speedDev=\"0\"/>\n"
      << fmt::format("  <route id=\"lead\" edges=\"{}\"/>\n  <route id=\"follow\" edges=\"{}\"/>\n",
                     RouteFromStraightPosition(spec, 0, 102.0), RouteFromStraightPosition(spec, 0, 96.0))
      << fmt::format("  <vehicle id=\"lead\" type=\"car\" route=\"lead\" depart=\"0\" departPos=\"{}\" departSpeed=\"0\"/>\n",
                     PositionOnStraightRoad(spec, 0, 102.0).pos_m)
      << fmt::format("  <vehicle id=\"f\" type=\"car\" route=\"follow\" depart=\"0\" departPos=\"{}\" departSpeed=\"0\" "
                     "insertionChecks=\"none\"/>\n</routes>\n",
                     PositionOnStraightRoad(spec, 0, 96.0).pos_m);
  }
  SumoSession session(Arguments(net, dir / "r.rou.xml"));
  session.traffic().Advance();
  for (const char* id : {"lead", "f"}) {
    libsumo::Vehicle::setSpeedMode(id, 0);
    libsumo::Vehicle::setSpeed(id, 0);
  }
  ASSERT_EQ(libsumo::Vehicle::getIDCount(), 2);
  const LeaderReading leader = session.traffic().Leader("f", 100);
  EXPECT_EQ(leader.id, "lead");
  EXPECT_NEAR(leader.gap_m, 1.0, 0.01) << "SUMO's getLeader: " << libsumo::Vehicle::getLeader("f", 100).second;
}


void WriteText(const fs::path& path, const std::string& text) {
  WriteFileAtomically(path, [&](std::ostream& out) { out << text; });
}

// Holds every vehicle present where it stands (speed mode 0, no lane changes of its own).
void HoldAll() {
  for (const std::string& id : libsumo::Vehicle::getIDList()) {
    libsumo::Vehicle::setSpeedMode(id, 0);
    libsumo::Vehicle::setLaneChangeMode(id, 0);
    libsumo::Vehicle::setSpeed(id, 0);
  }
}

// A lane drop built by netconvert: e1 (2 lanes) into e2 (1 lane); lane e1_0's link yields (state "m") to
// e1_1's. Vehicles stand on e1 at the given (id, lane, position).
fs::path WriteLaneDrop(const fs::path& dir, const std::vector<std::tuple<std::string, int, double>>& vehicles) {
  WriteText(dir / "drop.nod.xml", "<nodes><node id=\"A\" x=\"0\" y=\"0\"/><node id=\"B\" x=\"200\" y=\"0\"/><node id=\"C\" x=\"400\" y=\"0\"/></nodes>\n");
  WriteText(dir / "drop.edg.xml", "<edges><edge id=\"e1\" from=\"A\" to=\"B\" numLanes=\"2\" speed=\"20\"/>"
                                  "<edge id=\"e2\" from=\"B\" to=\"C\" numLanes=\"1\" speed=\"20\"/></edges>\n");
  WriteText(dir / "drop.con.xml", "<connections><connection from=\"e1\" to=\"e2\" fromLane=\"0\" toLane=\"0\"/>"
                                  "<connection from=\"e1\" to=\"e2\" fromLane=\"1\" toLane=\"0\"/></connections>\n");
  RunNetconvert({"netconvert", "--node-files", (dir / "drop.nod.xml").string(), "--edge-files", (dir / "drop.edg.xml").string(),
                 "--connection-files", (dir / "drop.con.xml").string(), "-o", (dir / "drop.net.xml").string(), "--no-turnarounds", "true",
                 "--offset.disable-normalization", "true", "--no-warnings", "true"},
                dir / "drop.netconvert.log", "lane drop");
  std::string routes = "<routes>\n  <vType id=\"car\" length=\"5\" width=\"1.8\" minGap=\"2.5\" sigma=\"0\" speedDev=\"0\"/>\n"
                       "  <route id=\"r\" edges=\"e1 e2\"/>\n";
  for (const auto& [id, lane, pos_m] : vehicles) {
    routes += fmt::format("  <vehicle id=\"{}\" type=\"car\" route=\"r\" depart=\"0\" departLane=\"{}\" departPos=\"{}\" departSpeed=\"0\" "
                          "insertionChecks=\"none\"/>\n", id, lane, pos_m);
  }
  WriteText(dir / "drop.rou.xml", routes + "</routes>\n");
  return dir / "drop.net.xml";
}

// A lane drop (WriteLaneDrop) running in SUMO, its vehicles departed and held where they stand.
class LaneDrop : public ::testing::Test {
 protected:
  void Start(const std::vector<std::tuple<std::string, int, double>>& vehicles) {
    const fs::path net = WriteLaneDrop(dir_.path(), vehicles);
    session_.emplace(Arguments(net, dir_ / "drop.rou.xml"));
    traffic().Advance();
    HoldAll();
  }
  Traffic& traffic() { return session_->traffic(); }
  testing::TempDir dir_;
  std::optional<SumoSession> session_;
};

// At a lane drop the car on the yielding lane follows the car of the priority lane that reaches the merge
// first, at the gap they will have once merged (their position difference less its length, the internal
// lanes being equally long); a car that merges after it is not its leader, and a car on the priority lane
// does not follow the yielding lane (SUMO's right of way: it goes first).
TEST_F(LaneDrop, TheYieldingCarFollowsTheCarThatMergesAheadOfIt) {
  Start({{"yield", 0, 150.0}, {"ahead", 1, 160.0}, {"behind", 1, 120.0}, {"minor_ahead", 0, 185.0}});
  traffic().Advance();
  ASSERT_EQ(libsumo::Vehicle::getIDCount(), 4);
  ASSERT_EQ(libsumo::Vehicle::getLaneID("yield"), "e1_0");
  ASSERT_EQ(libsumo::Vehicle::getLaneID("ahead"), "e1_1");
  ASSERT_TRUE(libsumo::Vehicle::getLeader("yield", 100).first == "minor_ahead");  // getLeader sees its own lane only
  const LeaderReading leader = traffic().Leader("yield", 100);
  EXPECT_EQ(leader.id, "ahead");
  EXPECT_NEAR(leader.gap_m, (160.0 - 150.0) - 5.0, 1e-6);
  // ... in merge order: with its distance to the merge point, the end of its lane and of the internal lane.
  EXPECT_NEAR(leader.merge_point_m,
              libsumo::Lane::getLength("e1_0") - 150.0 + libsumo::Lane::getLength(libsumo::Lane::getLinks("e1_0").front().approachedInternal), 1e-6);
  // Beyond the range: the merge is 46 m + the internal lane ahead.
  EXPECT_NE(traffic().Leader("yield", 8.0).id, "ahead");
  // The priority lane's car behind is not led by the yielding lane's cars.
  EXPECT_EQ(traffic().Leader("behind", 100).id, "ahead");
  EXPECT_TRUE(std::isnan(traffic().Leader("behind", 100).merge_point_m));  // getLeader's: not in merge order
}

// A car with the right of way behind, due at the merge first: the yielding car's leader is the stop line at
// its lane's end, standing; the same car slow enough to come after it is not a leader at all.
TEST_F(LaneDrop, TheYieldingCarStopsForAFasterCarWithTheRightOfWay) {
  Start({{"yield", 0, 150.0}, {"fast", 1, 120.0}});
  const auto drive = [&](double fast_mps) {
    libsumo::Vehicle::setSpeed("yield", 5.0);
    libsumo::Vehicle::setSpeed("fast", fast_mps);
    traffic().Advance();
    return traffic().Leader("yield", 100);
  };
  const LeaderReading due_first = drive(20.0);
  EXPECT_EQ(due_first.id, "fast");
  EXPECT_TRUE(due_first.stop_line);
  EXPECT_NEAR(due_first.gap_m, libsumo::Lane::getLength("e1_0") - libsumo::Vehicle::getLanePosition("yield"), 1e-9);
  // At 2 m/s it reaches the merge some 40 s from now, long after the yielding car has crossed it.
  for (int step = 0; step < 10; ++step) drive(2.0);
  EXPECT_EQ(drive(2.0).id, "");
}

// A car standing at its stop line crosses the merge accelerating at its vType's accel: it goes before a car
// with the right of way due after it has cleared the merge (its distance to the merge point and its length
// more, d = a t^2 / 2) and a headway of 1 s, and waits for one due sooner. (At its standing speed it would
// wait for every car due within 80 s.)
TEST_F(LaneDrop, AStandingYieldingCarGoesWhenItCanClearTheMergeAccelerating) {
  const auto to_merge_m = [](const std::string& id) {
    const std::string lane = libsumo::Vehicle::getLaneID(id);
    return libsumo::Lane::getLength(lane) - libsumo::Vehicle::getLanePosition(id) +
           libsumo::Lane::getLength(libsumo::Lane::getLinks(lane).front().approachedInternal);
  };
  for (const double priority_at_m : {90.0, 175.0}) {
    Start({{"yield", 0, 190.0}, {"priority", 1, priority_at_m}});
    libsumo::Vehicle::setSpeed("priority", 10.0);
    traffic().Advance();
    ASSERT_EQ(libsumo::Vehicle::getSpeed("yield"), 0.0);
    const double accel_mps2 = libsumo::Vehicle::getAccel("yield");
    const double clears_s = std::sqrt(2.0 * (to_merge_m("yield") + 5.0) / accel_mps2) + 1.0;
    const double due_s = to_merge_m("priority") / 10.0;
    const LeaderReading leader = traffic().Leader("yield", 100);
    if (priority_at_m < 100) {
      ASSERT_GT(due_s, clears_s + 2.0);  // the set-up: clearly after
      EXPECT_EQ(leader.id, "") << "due in " << due_s << " s, cleared in " << clears_s << " s";
    } else {
      ASSERT_LT(due_s, clears_s - 1.0);  // clearly before
      EXPECT_EQ(leader.id, "priority");
      EXPECT_TRUE(leader.stop_line);
    }
  }
}

// A car with the right of way follows a car of the yielding lane that merges first only when that one can
// no longer stop before its stop line (at 15 m/s, 6 m before it, with decel 4.5); standing there, it waits.
TEST_F(LaneDrop, TheCarWithTheRightOfWayFollowsACommittedMerger) {
  Start({{"merger", 0, 180.0}, {"priority", 1, 160.0}});
  traffic().Advance();
  ASSERT_EQ(libsumo::Vehicle::getIDCount(), 2);
  EXPECT_EQ(traffic().Leader("priority", 100).id, "");  // the merger stands: it yields
  libsumo::Vehicle::setSpeed("merger", 15.0);
  libsumo::Vehicle::setSpeed("priority", 15.0);
  traffic().Advance();
  ASSERT_EQ(libsumo::Vehicle::getLaneID("merger"), "e1_0");
  ASSERT_GT(15.0 * 15.0, 2.0 * libsumo::Vehicle::getDecel("merger") * (libsumo::Lane::getLength("e1_0") - libsumo::Vehicle::getLanePosition("merger")));
  const LeaderReading leader = traffic().Leader("priority", 100);
  EXPECT_EQ(leader.id, "merger");
  EXPECT_FALSE(leader.stop_line);
  EXPECT_NEAR(leader.gap_m, libsumo::Vehicle::getLanePosition("merger") - libsumo::Vehicle::getLanePosition("priority") - 5.0, 1e-6);
}

// A car with the right of way already in the junction, alongside the yielding car at its lane's end, stays a
// leader in merge order: SUMO's getLeader sees it on the internal lane too, at a gap that is no distance along
// either lane (measured, merging scenario, seed 8, t = 808.4 s: -0.3 m beside a car 2.2 m ahead), which would
// bind more than any other reading and was passed to the model as it is.
TEST_F(LaneDrop, ACarInTheJunctionAlongsideIsALeaderInMergeOrder) {
  Start({{"yield", 0, 0.0}, {"priority", 1, 0.0}});
  const double end_m = libsumo::Lane::getLength("e1_0");
  libsumo::Vehicle::moveTo("yield", "e1_0", end_m - 0.5);
  libsumo::Vehicle::moveTo("priority", "e1_1", end_m - 0.5);
  libsumo::Vehicle::setSpeed("priority", 5.0);
  for (int step = 0; step < 100 && libsumo::Vehicle::getLaneID("priority").rfind(':', 0) != 0; ++step) traffic().Advance();
  ASSERT_EQ(libsumo::Vehicle::getLaneID("priority").rfind(':', 0), 0u) << libsumo::Vehicle::getLaneID("priority");
  ASSERT_EQ(libsumo::Vehicle::getLaneID("yield"), "e1_0");
  const auto sumo = libsumo::Vehicle::getLeader("yield", 100);
  const LeaderReading leader = traffic().Leader("yield", 100);
  EXPECT_EQ(leader.id, "priority") << "getLeader: " << sumo.first << " at " << sumo.second;
  EXPECT_TRUE(std::isfinite(leader.merge_point_m)) << "gap " << leader.gap_m << "; getLeader: " << sumo.first << " at " << sumo.second;
  EXPECT_GE(BindingGap(leader), 0.0);
}

// Two cars at 10 m/s on a straight two-lane road with 3 s lane changes (lanechange.duration), held to their
// speed (speed mode 0, no lane changes of their own): `first` at 100 m on lane 0, `second` on lane 1.
class LaneChange : public ::testing::Test {
 protected:
  void Start(const std::string& first, const std::string& second, double second_at_m) {
    const fs::path net = BuildStraightNetwork(dir_.path(), StraightNetworkSpec{1, 2, 500.0, 30.0, 50.0});
    WriteText(dir_ / "r.rou.xml",
              fmt::format("<routes>\n  <vType id=\"car\" length=\"5\" width=\"1.8\" minGap=\"2.5\" sigma=\"0\" speedDev=\"0\"/>\n"
                          "  <route id=\"r\" edges=\"road0\"/>\n"
                          "  <vehicle id=\"{}\" type=\"car\" route=\"r\" depart=\"0\" departLane=\"0\" departPos=\"100\" departSpeed=\"10\"/>\n"
                          "  <vehicle id=\"{}\" type=\"car\" route=\"r\" depart=\"0\" departLane=\"1\" departPos=\"{}\" departSpeed=\"10\"/>\n"
                          "</routes>\n",
                          first, second, second_at_m));
    std::vector<std::string> arguments = Arguments(net, dir_ / "r.rou.xml");
    arguments.insert(arguments.end(), {"--lanechange.duration", "3"});
    session_.emplace(arguments);
    traffic().Advance();
    for (const std::string& id : {first, second}) {
      libsumo::Vehicle::setSpeedMode(id, 0);
      libsumo::Vehicle::setLaneChangeMode(id, 0);
      libsumo::Vehicle::setSpeed(id, 10);
    }
  }
  void Advance(int steps) {
    for (int step = 0; step < steps; ++step) traffic().Advance();
  }
  Traffic& traffic() { return session_->traffic(); }
  testing::TempDir dir_;
  std::optional<SumoSession> session_;
};

// While a lane change moves a car sideways, it follows the nearest car on the lane it is moving onto,
// although getLeader still reports its own lane's (none here).
TEST_F(LaneChange, ACarChangingLanesFollowsTheTargetLanesLeader) {
  Start("c", "l", 130.0);
  EXPECT_EQ(traffic().Leader("c", 100).id, "");
  libsumo::Vehicle::changeLane("c", 1, 10);
  Advance(5);
  ASSERT_EQ(libsumo::Vehicle::getLaneID("c"), "road0_0");  // not yet halfway
  ASSERT_GT(libsumo::Vehicle::getLateralLanePosition("c"), 0.1);
  ASSERT_EQ(libsumo::Vehicle::getLeader("c", 100).first, "");
  const LeaderReading leader = traffic().Leader("c", 100);
  EXPECT_EQ(leader.id, "l");
  EXPECT_NEAR(leader.gap_m, libsumo::Vehicle::getLanePosition("l") - libsumo::Vehicle::getLanePosition("c") - 5.0, 1e-6);
  // And past halfway, on the target lane, getLeader's own reading.
  Advance(20);
  ASSERT_EQ(libsumo::Vehicle::getLaneID("c"), "road0_1");
  EXPECT_EQ(traffic().Leader("c", 100).id, "l");
}

// A car ahead changing onto the lane is the leader of the car behind on that lane from the start of its
// change, although getLeader reports it only past halfway.
TEST_F(LaneChange, ACarChangingOntoTheLaneIsALeaderFromTheStartOfItsChange) {
  Start("f", "c", 112.0);
  EXPECT_EQ(traffic().Leader("f", 100).id, "");
  libsumo::Vehicle::changeLane("c", 0, 10);
  Advance(5);
  ASSERT_EQ(libsumo::Vehicle::getLaneID("c"), "road0_1");  // not yet halfway
  ASSERT_LT(libsumo::Vehicle::getLateralLanePosition("c"), -0.1);
  ASSERT_EQ(libsumo::Vehicle::getLeader("f", 100).first, "");
  const LeaderReading leader = traffic().Leader("f", 100);
  EXPECT_EQ(leader.id, "c");
  EXPECT_NEAR(leader.gap_m, libsumo::Vehicle::getLanePosition("c") - 5.0 - libsumo::Vehicle::getLanePosition("f"), 1e-6);
  // Past halfway, on the lane: getLeader's own reading.
  Advance(20);
  ASSERT_EQ(libsumo::Vehicle::getLaneID("c"), "road0_0");
  EXPECT_EQ(traffic().Leader("f", 100).id, "c");
}

}  // namespace
}  // namespace aida::sumo
