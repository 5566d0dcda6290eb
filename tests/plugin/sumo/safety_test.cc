// The safety envelope and the contact classification, without SUMO: the envelope's safe speed against its
// defining condition, minimal intervention, and a closed-loop property (a follower that always asks for full
// throttle never hits a leader braking as assumed).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "sumo/contacts.h"
#include "sumo/safety_envelope.h"
#include "sumo/traffic.h"

namespace aida::sumo {
namespace {

constexpr double kDt = 0.1;
const EnvelopeVehicle kCar{4.5, 9.0};

// The envelope's condition for a next speed v_next (header of safety_envelope.h), as its residual: >= 0 safe.
double ConditionSlack(const EnvelopeReading& r, double v_next, double margin_m, double b_f) {
  const double b_l = std::max(r.leader_decel_mps2, b_f);
  const double v_l = std::max(0.0, r.leader_speed_mps - b_l * kDt);
  const double gap_after = r.gap_m + (v_l - v_next) * kDt;
  const double leader_stop = std::max(0.0, v_l * v_l / (2 * b_l) - v_l * kDt / 2);
  return gap_after - margin_m - (v_next * v_next / (2 * b_f) - leader_stop);
}

TEST(SafetyEnvelope, SafeSpeedIsTheLargestSpeedThatKeepsTheCondition) {
  const SafetyEnvelope envelope(0.5, kDt);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> speed(0, 30), gap(0.6, 80), decel(1, 9);
  for (int i = 0; i < 1000; ++i) {
    const EnvelopeReading r{speed(rng), gap(rng), speed(rng), decel(rng)};
    const double safe = envelope.SafeSpeed(kCar, r);
    ASSERT_GT(safe, 0);
    EXPECT_NEAR(ConditionSlack(r, safe, 0.5, kCar.decel_mps2), 0.0, 1e-9);
    EXPECT_LT(ConditionSlack(r, safe + 1e-3, 0.5, kCar.decel_mps2), 0.0);
  }
  // A gap already inside the margin behind a stopped leader: stand still.
  EXPECT_EQ(envelope.SafeSpeed(kCar, {3.0, 0.4, 0.0, 4.5}), 0.0);
}

// Of several leader readings the one with the lowest BindingSpeedSquared binds. A car in merge order still
// alongside binds at its merge point, standing: a car 0.7 m ahead on the lane binds before one alongside
// whose merge point is 5 m ahead, though the latter's merged gap (-1.8 m) is the smaller. Without a merge
// point a negative gap binds at once; a stop line stands whatever the speed passed.
TEST(SafetyEnvelope, AReadingBindsByTheSpeedItAllowsAndACarInMergeOrderAtItsMergePoint) {
  constexpr double kDecel = 1.8;
  LeaderReading ahead{"ahead", 0.7};
  LeaderReading merging{"merging", -1.8};
  merging.merge_point_m = 5.0;
  EXPECT_DOUBLE_EQ(BindingSpeedSquared(ahead, 0.6, kDecel), 0.36 + 2 * kDecel * 0.7);
  EXPECT_DOUBLE_EQ(BindingSpeedSquared(merging, 0.6, kDecel), 2 * kDecel * 5.0);
  EXPECT_LT(BindingSpeedSquared(ahead, 0.6, kDecel), BindingSpeedSquared(merging, 0.6, kDecel));
  merging.merge_point_m = -0.3;  // past the merge point: stop now
  EXPECT_DOUBLE_EQ(BindingSpeedSquared(merging, 0.6, kDecel), 0.0);
  const LeaderReading alongside{"alongside", -1.8};  // not in merge order
  EXPECT_DOUBLE_EQ(BindingSpeedSquared(alongside, 0.6, kDecel), 0.36 - 2 * kDecel * 1.8);
  EXPECT_LT(BindingSpeedSquared(alongside, 0.6, kDecel), BindingSpeedSquared(ahead, 0.6, kDecel));
  const LeaderReading line{"foe", 10.0, true};
  EXPECT_DOUBLE_EQ(BindingSpeedSquared(line, 25.0, kDecel), 2 * kDecel * 10.0);
}

// A leader in merge order still beside the follower (merged gap < 0): the follower must be able to stop before
// the merge point, as behind a standing car there, however fast the leader; once behind it (gap >= 0), or
// for a leader not in merge order, Gipps' condition on the gap as before.
TEST(SafetyEnvelope, ALeaderAlongsideBeforeAMergeBindsAtTheMergePoint) {
  const SafetyEnvelope envelope(0.5, kDt);
  const EnvelopeReading alongside{15.5, -1.7, 20.0, 4.5, 20.0};  // the leader 4.5 m/s faster, the merge 20 m ahead
  const double safe = envelope.SafeSpeed(kCar, alongside);
  EXPECT_NEAR(ConditionSlack({15.5, 20.0, 0.0, 4.5}, safe, 0.5, kCar.decel_mps2), 0.0, 1e-9);
  EXPECT_NEAR(safe, 4.5 * (std::sqrt(kDt * kDt + 2 * (20.0 - 0.5) / 4.5) - kDt), 1e-12);  // closed form, standing leader
  EXPECT_TRUE(envelope.Filter(kCar, alongside, 15.5).intervened);  // 15.5 m/s needs 28 m to stop at 4.5 m/s^2
  // Far enough from the merge, no intervention.
  EXPECT_FALSE(envelope.Filter(kCar, {15.5, -1.7, 20.0, 4.5, 40.0}, 15.5).intervened);
  // Without a merge point the same gap is Gipps' (the leader's stopping distance counts): no intervention.
  EXPECT_FALSE(envelope.Filter(kCar, {15.5, -1.7, 20.0, 4.5}, 15.5).intervened);
  // Behind it: the merge point no longer matters.
  EXPECT_EQ(envelope.SafeSpeed(kCar, {15.5, 2.0, 20.0, 4.5, 20.0}), envelope.SafeSpeed(kCar, {15.5, 2.0, 20.0, 4.5}));
}

TEST(SafetyEnvelope, PassesSafeCommandsUnchangedAndReplacesOthersByTheLeastBraking) {
  const SafetyEnvelope envelope(0.5, kDt);
  const EnvelopeReading r{15.0, 16.0, 10.0, 4.5};  // closing at 5 m/s, 16 m behind
  const double safe = envelope.SafeSpeed(kCar, r);
  ASSERT_LT(safe, 15.0);
  ASSERT_GT(safe, 15.0 - kCar.emergency_decel_mps2 * kDt);
  const EnvelopeDecision pass = envelope.Filter(kCar, r, safe - 0.2);
  EXPECT_FALSE(pass.intervened);
  EXPECT_EQ(pass.speed_mps, safe - 0.2);  // bit-identical
  const EnvelopeDecision replaced = envelope.Filter(kCar, r, 15.1);
  EXPECT_TRUE(replaced.intervened);
  EXPECT_EQ(replaced.speed_mps, safe);
  // When no braking within emergencyDecel restores the condition, the hardest braking is applied.
  const EnvelopeReading hopeless{25.0, 3.0, 0.0, 4.5};
  const EnvelopeDecision hardest = envelope.Filter(kCar, hopeless, 25.0);
  EXPECT_TRUE(hardest.intervened);
  EXPECT_DOUBLE_EQ(hardest.speed_mps, 25.0 - kCar.emergency_decel_mps2 * kDt);
}

TEST(SafetyEnvelope, NoLeaderBeyondTheLookaheadCanCauseAnIntervention) {
  const SafetyEnvelope envelope(0.5, kDt);
  for (double v : {0.0, 5.0, 15.0, 33.0}) {
    const double lookahead = envelope.LookaheadDistance(kCar, v, 2.6);
    const EnvelopeDecision d = envelope.Filter(kCar, {v, lookahead + 1e-6, 0.0, 9.0}, v + 2.6 * kDt);
    EXPECT_FALSE(d.intervened) << v;
  }
}

// Closed loop with SUMO's Euler kinematics: followers that always command +3 m/s^2, behind leaders that
// cruise and then brake at their decel (2-9 m/s^2, gentler or harder than the follower's 4.5) down to a stop. With the envelope no follower ever reaches the
// leader. Starts that are already unsafe (the follower cannot keep its speed) are skipped: the envelope cannot
// undo the past.
TEST(SafetyEnvelope, FullThrottleFollowerNeverHitsALeaderBrakingAsAssumed) {
  const SafetyEnvelope envelope(0.5, kDt);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> speed(0, 30), gap(1, 60), decel(2, 9), start(0, 10);
  int trials = 0;
  while (trials < 300) {
    double v = speed(rng), v_l = speed(rng), g = gap(rng);
    const double b_l = decel(rng), brake_at_s = start(rng);
    if (envelope.SafeSpeed(kCar, {v, g, v_l, b_l}) < v) continue;
    ++trials;
    double min_gap = g;
    for (int k = 0; k < 600; ++k) {
      const double t = k * kDt;
      const double v_l_next = t < brake_at_s ? v_l : std::max(0.0, v_l - b_l * kDt);
      const EnvelopeDecision d = envelope.Filter(kCar, {v, g, v_l, b_l}, v + 3.0 * kDt);
      const double v_next = d.speed_mps;
      g += (v_l_next - v_next) * kDt;  // Euler: positions move with the new speeds
      v = v_next;
      v_l = v_l_next;
      min_gap = std::min(min_gap, g);
    }
    EXPECT_GT(min_gap, 0.0) << "trial " << trials;
  }
}

TEST(SafetyEnvelope, RefusesAMeaninglessMargin) {
  EXPECT_THROW(SafetyEnvelope(-1, kDt), InputError);
  EXPECT_THROW(SafetyEnvelope(std::nan(""), kDt), InputError);
}

TEST(AccelerationHistory, KeepsTheLastThreeSeconds) {
  AccelerationHistory h;
  EXPECT_TRUE(std::isnan(h.min_realised_mps2()));
  for (int i = 0; i < 40; ++i) h.Push(-i * 0.1, i == 35 ? -5.0 : -i * 0.1);
  EXPECT_EQ(h.size(), AccelerationHistory::kSteps);
  EXPECT_NEAR(h.min_commanded_mps2(), -3.9, 1e-6);             // steps 10..39 are kept
  EXPECT_NEAR(h.mean_commanded_mps2(), -(10 + 39) / 2.0 * 0.1, 1e-5);
  EXPECT_NEAR(h.min_realised_mps2(), -5.0, 1e-6);
  EXPECT_EQ(h.overridden_steps(), 1);
}

ContactParty MakeParty(const char* vehicle, const char* model, bool controlled, double speed_mps, const AccelerationHistory* history) {
  ContactParty p;
  p.vehicle = vehicle;
  p.model = model;
  p.controlled = controlled;
  p.speed_mps = speed_mps;
  p.decel_mps2 = 4.5;
  p.history = history;
  return p;
}

TEST(ClassifyContact, PrimarySecondaryCutInAndSumo) {
  // Every model-driven striker has followed the struck vehicle since it was 10 m ahead.
  const auto Classify = [](ContactParty striker, const ContactParty& struck) {
    striker.leader = struck.vehicle;
    striker.leader_entry_gap_m = 10;
    striker.min_gap_m = 2.5;
    return ClassifyContact(striker, struck);
  };
  AccelerationHistory hard, gentle;
  for (int i = 0; i < 30; ++i) {
    hard.Push(-9, -9);
    gentle.Push(-1, -1);
  }
  // Strikers close in at 2 m/s.
  const ContactParty model_car = MakeParty("m", "aida", true, 12, &gentle);
  const ContactParty braking_model_car = MakeParty("m", "aida", true, 10, &hard);
  const ContactParty sumo_car = MakeParty("s", "sumo:car", false, 12, nullptr);
  const ContactParty struck_sumo_car = MakeParty("s", "sumo:car", false, 10, nullptr);
  const ContactParty struck_model_car = MakeParty("m", "aida", true, 10, &gentle);
  EXPECT_EQ(Classify(model_car, struck_sumo_car), ContactClass::kPrimary);
  EXPECT_EQ(Classify(model_car, braking_model_car), ContactClass::kPrimary);
  EXPECT_EQ(Classify(sumo_car, braking_model_car), ContactClass::kSecondary);
  EXPECT_EQ(Classify(sumo_car, struck_model_car), ContactClass::kSumo);
  EXPECT_EQ(Classify(sumo_car, struck_sumo_car), ContactClass::kSumo);
  // A faster vehicle that the striker touches moved into its path; two cars at rest are no cut-in.
  EXPECT_EQ(Classify(struck_model_car, model_car), ContactClass::kCutIn);
  EXPECT_EQ(Classify(struck_sumo_car, sumo_car), ContactClass::kCutIn);
  const ContactParty model_car_at_rest = MakeParty("m", "aida", true, 0, &gentle), sumo_car_at_rest = MakeParty("s", "sumo:car", false, 0, nullptr);
  EXPECT_EQ(Classify(model_car_at_rest, sumo_car_at_rest), ContactClass::kPrimary);
}

// A model car whose leader came in (a lane change or merge of either) already inside its minGap, or in the
// step of the contact, did not run into it; one whose leader came in farther away did, however long ago.
TEST(ClassifyContact, ALeaderThatCameInsideTheMinGapOrDuringTheStepIsACutIn) {
  AccelerationHistory gentle;
  gentle.Push(-1, -1);
  const ContactParty struck = MakeParty("s", "sumo:car", false, 10, nullptr);
  ContactParty striker = MakeParty("m", "aida", true, 10.5, &gentle);
  striker.min_gap_m = 2.0;
  striker.leader = "s";
  striker.leader_since_s = 100;
  striker.leader_entry_gap_m = 2.0;  // SUMO reports 0 beyond the minGap: beside or onto it
  EXPECT_EQ(ClassifyContact(striker, struck), ContactClass::kCutIn);
  striker.leader_entry_gap_m = 2.01;
  EXPECT_EQ(ClassifyContact(striker, struck), ContactClass::kPrimary);
  striker.leader = "other";  // not its leader in the step before: it came in during the contact's step
  EXPECT_EQ(ClassifyContact(striker, struck), ContactClass::kCutIn);
}

}  // namespace
}  // namespace aida::sumo
