#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "core/error.h"
#include "interaction/ngsim_convert.h"
#include "interaction/ngsim_reader.h"

namespace aida::interaction {
namespace {

constexpr double ft = 0.3048;

// One original-form row: the 18 whitespace-separated columns (Global_*, v_Vel, v_Acc, Following and the
// headways are not read: arbitrary values).
std::string OriginalRow(int id, int frame, double local_x_ft, double local_y_ft, int lane, int preceding = 0) {
  std::ostringstream s;
  s << id << "   " << frame << " 100 " << 1113433135300 + 100L * frame << " " << local_x_ft << " " << local_y_ft
    << " 6042842.1 2133117.9 15.0 6.0 2 30.00 0.00 " << lane << " " << preceding << " 0 40.5 1.35\n";
  return s.str();
}

// Vehicle 1 (lane 2) follows vehicle 2 for 6 s, vehicle 3 changes from lane 1 to lane 2 at frame 30, and the
// id 1 comes back after a gap (frames 100-120): another vehicle.
std::string OriginalFixture() {
  std::string text;
  for (int f = 1; f <= 60; ++f) text += OriginalRow(1, f, 18.0, 100.0 + 3.0 * (f - 1), 2, 2);
  for (int f = 100; f <= 120; ++f) text += OriginalRow(1, f, 18.0, 900.0 + 3.0 * (f - 100), 2);
  for (int f = 1; f <= 60; ++f) text += OriginalRow(2, f, 18.0, 200.0 + 3.0 * (f - 1), 2);
  for (int f = 1; f <= 60; ++f) text += OriginalRow(3, f, f < 30 ? 6.0 : 18.0, 400.0 + 3.0 * (f - 1), f < 30 ? 1 : 2);
  return text;
}

TEST(Ngsim, OriginalFormConvertsEveryFieldToTheInteractionLayout) {
  const NgsimFile file = ParseNgsim(OriginalFixture(), "trajectories-0400-0415.txt");
  EXPECT_FALSE(file.csv);
  ASSERT_EQ(file.rows.size(), 201u);
  EXPECT_EQ(file.rows[0].preceding, 2);
  const std::vector<ConvertedScenario> scenarios = ConvertNgsim({file});
  ASSERT_EQ(scenarios.size(), 1u);
  const ConvertedScenario& s = scenarios[0];
  EXPECT_EQ(s.name, "NGSIM_NGSIM");
  ASSERT_EQ(s.recordings.size(), 1u);
  const ConvertedRecording& r = s.recordings[0];
  // Tracks: vehicle 1's two runs, vehicle 2, vehicle 3.
  EXPECT_EQ(r.summary["tracks"], 4);
  EXPECT_EQ(r.summary["vehicle_ids"], 3);
  EXPECT_EQ(r.summary["split_at_frame_gaps"], 1);
  ASSERT_EQ(r.rows.size(), 201u);
  const TrackRow& first = r.rows[0];
  EXPECT_EQ(first.track_id, 1);
  EXPECT_EQ(first.frame_id, 1);
  EXPECT_EQ(first.timestamp_ms, 100);
  EXPECT_EQ(first.agent_type, "car");
  EXPECT_NEAR(first.x_m, ft * (100.0 - 7.5), 1e-9);  // the front centre moved back by half of 15 ft
  EXPECT_NEAR(first.y_m, -ft * 18.0, 1e-9);          // y = -Local_X: left positive
  EXPECT_NEAR(first.vx_mps, ft * 30.0, 1e-9);        // 3 ft per 0.1 s frame, one-sided at the start
  EXPECT_NEAR(first.vy_mps, 0.0, 1e-12);
  EXPECT_EQ(first.psi_rad, 0.0);
  EXPECT_NEAR(first.length_m, ft * 15.0, 1e-12);
  EXPECT_NEAR(first.width_m, ft * 6.0, 1e-12);
  // NGSIM's Preceding of vehicle 1 (Vehicle_ID 2) is converted track 3 at the same frame.
  ASSERT_EQ(r.preceding_track_id.size(), r.rows.size());
  EXPECT_EQ(r.preceding_track_id[0], 3);
  EXPECT_EQ(r.preceding_track_id[60], 0);
  const TrackRow& second_run = r.rows[60];
  EXPECT_EQ(second_run.track_id, 2);
  EXPECT_EQ(second_run.frame_id, 100);
  EXPECT_NEAR(second_run.x_m, ft * (900.0 - 7.5), 1e-9);
  // Vehicle 3 (track 4) during its lane change: lateral velocity from the position difference.
  const TrackRow& change = r.rows[81 + 60 + 28];
  EXPECT_EQ(change.track_id, 4);
  EXPECT_EQ(change.frame_id, 29);
  EXPECT_NEAR(change.vy_mps, -ft * 12.0 / 0.2, 1e-9);
  EXPECT_NEAR(change.psi_rad, -0.3, 1e-12);  // clamped: a lane change on a freeway, not a turn
  // Lanes: medians of the observed y, bounds midway, outer bounds half the spacing out.
  ASSERT_EQ(s.lanelets.size(), 2u);
  EXPECT_NEAR(s.lanes["1"]["centre_y_m"].get<double>(), -ft * 6.0, 1e-9);
  EXPECT_NEAR(s.lanes["2"]["centre_y_m"].get<double>(), -ft * 18.0, 1e-9);
  EXPECT_NEAR(s.lanes["1"]["width_m"].get<double>(), ft * 12.0, 1e-9);
  EXPECT_NEAR(s.lanes["2"]["x_range_m"][1].get<double>(), ft * (960.0 - 7.5), 1e-9);  // vehicle 1's second run ends at 900 + 3 x 20 ft
  EXPECT_EQ(s.lanelet_ids, (std::set<long>{1001, 1002}));
}

TEST(Ngsim, OpenDataCsvIsReadByColumnNameAndSplitByLocation) {
  std::string text = "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_length,v_Width,v_Class,v_Vel,v_Acc,"
                     "Lane_ID,O_Zone,D_Zone,Int_ID,Section_ID,Direction,Movement,Preceding,Following,Space_Headway,Time_Headway,Location\n";
  for (int f = 1; f <= 3; ++f) {
    text += "5," + std::to_string(f) + ",3,0,12.0," + std::to_string(50 + f) + ",0,0,16.0,6.5,3,10,0,3,,,,,,,0,0,0,0,i-80\n";
    text += "5," + std::to_string(f) + ",3,0,30.0," + std::to_string(80 + f) + ",0,0,14.0,6.0,1,10,0,4,,,,,,,0,0,0,0,us-101\n";
  }
  text += "5,3,3,0,12.0,53,0,0,16.0,6.5,3,10,0,3,,,,,,,0,0,0,0,i-80\n";  // an identical repeat
  const NgsimFile file = ParseNgsim(text, "ngsim.csv");
  EXPECT_TRUE(file.csv);
  EXPECT_EQ(file.locations, (std::vector<std::string>{"i-80", "us-101"}));
  const std::vector<ConvertedScenario> scenarios = ConvertNgsim({file});
  ASSERT_EQ(scenarios.size(), 2u);
  EXPECT_EQ(scenarios[0].name, "NGSIM_I-80");
  EXPECT_EQ(scenarios[1].name, "NGSIM_US-101");
  EXPECT_EQ(scenarios[0].recordings[0].rows.size(), 3u);
  EXPECT_EQ(scenarios[0].recordings[0].summary["identical_repeats_dropped"], 1);
  EXPECT_EQ(scenarios[0].recordings[0].rows[0].agent_type, "truck");
  EXPECT_EQ(scenarios[1].recordings[0].rows[0].agent_type, "motorcycle");
  EXPECT_NEAR(scenarios[1].recordings[0].rows[2].x_m, ft * (83.0 - 7.0), 1e-9);
}

void ExpectError(const std::string& text, const std::string& needle) {
  try {
    ParseNgsim(text, "bad.txt");
    ADD_FAILURE() << "accepted input, expected an error with '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Ngsim, MalformedInputNamesFileLineAndField) {
  const std::string good = OriginalRow(1, 1, 18.0, 100.0, 2);
  ExpectError("", "bad.txt: empty file");
  ExpectError(good + "1 2 100 0 nan 103 0 0 15 6 2 30 0 2 0 0 0 0\n", "bad.txt:2: field 'Local_X': value must be finite");
  ExpectError(good + "1 2 100 0 18 1x3 0 0 15 6 2 30 0 2 0 0 0 0\n", "bad.txt:2: field 'Local_Y': not a number");
  ExpectError(good + "1 2 100 0 18 103 0 0 15 6 2 30 0 2 0 0\n", "bad.txt:2: field 'row': has 16 fields, expected 18");
  ExpectError(good + "1 2 100 0 18 103 0 0 15 0 2 30 0 2 0 0 0 0\n", "field 'v_Width': must be > 0");
  ExpectError(good + "1 2.5 100 0 18 103 0 0 15 6 2 30 0 2 0 0 0 0\n", "field 'Frame_ID': not an integer");
  ExpectError(good + "1 2 100 0 18 103 0 0 15 6 2 30 0 0 0 0 0 0\n", "field 'Lane_ID': must be >= 1");
  ExpectError("Vehicle_ID,Frame_ID,Local_X,Local_Y,v_Length,v_Width,v_Class,Preceding\n1,1,0,0,15,6,2,0\n", "bad.txt:1: field 'Lane_ID': missing column");
}

}  // namespace
}  // namespace aida::interaction
