#include "preprocess/recorded_leads.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "test_util/synthetic_road.h"

namespace aida::preprocess {
namespace {

TEST(LeadAgreement, CountsSameOtherAndMissingRecordedLeadsPerKeptFrame) {
  Dataset d;
  Episode e;
  e.recording = "s/vehicle_tracks_000";
  e.track_id = 1;
  e.lead_track_id = 2;
  e.steps.setZero(4, kNumColumns);
  for (int t = 0; t < 4; ++t) e.steps(t, kTimeMs) = 100.0 * (10 + t);  // frames 10..13
  d.episodes.push_back(e);
  RecordedLeads leads;
  leads.lead_of[{1, 10}] = 2;  // the same lead
  leads.lead_of[{1, 11}] = 5;  // another vehicle
  leads.lead_of[{1, 12}] = 0;  // none recorded; frame 13 is not annotated
  const nlohmann::json a = LeadAgreement(d, {{"s/vehicle_tracks_000", leads}});
  EXPECT_EQ(a["frames_compared"], 3);
  EXPECT_EQ(a["same_lead"], 1);
  EXPECT_EQ(a["other_lead"], 1);
  EXPECT_EQ(a["no_recorded_lead"], 1);
  EXPECT_EQ(a["frames_not_annotated"], 1);
  EXPECT_DOUBLE_EQ(a["agreement"].get<double>(), 1.0 / 3.0);
  EXPECT_TRUE(LeadAgreement(d, {}).is_null());
}

TEST(ReadRecordedLeads, RefusesANonIntegerIdWithFileAndLine) {
  testing::TempDir dir;
  std::ofstream(dir / "leads_vehicle_tracks_000.csv") << "track_id,frame_id,lead_track_id\n1,10,2\n1,11,2.5\n";
  EXPECT_EQ(RecordedLeadsPath(dir / "vehicle_tracks_000.csv"), dir / "leads_vehicle_tracks_000.csv");
  try {
    ReadRecordedLeads(dir / "leads_vehicle_tracks_000.csv");
    ADD_FAILURE() << "accepted a fractional lead id";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("leads_vehicle_tracks_000.csv:3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace aida::preprocess
