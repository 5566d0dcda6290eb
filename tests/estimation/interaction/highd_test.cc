#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "core/error.h"
#include "interaction/band_limited_resampling.h"
#include "interaction/highd_convert.h"
#include "interaction/highd_reader.h"

namespace aida::interaction {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<double> Sampled(int n, double rate_hz, const std::function<double(double)>& f) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = f(i / rate_hz);
  return x;
}

TEST(BandLimitedResampling, ConstantsAndLinearTrendsPassExactlyToTheEnds) {
  const std::vector<double> ramp = Sampled(101, 25.0, [](double t) { return 3.0 + 30.0 * t; });  // 4 s at 25 Hz
  const std::vector<double> y = ResampleBandLimited(ramp, 25.0, 0.0, 10.0, 41);
  for (int k = 0; k < 41; ++k) EXPECT_NEAR(y[k], 3.0 + 30.0 * k / 10.0, 1e-9) << k;
  const std::vector<double> c = ResampleBandLimited(std::vector<double>(7, 2.5), 25.0, 0.04, 10.0, 2);
  EXPECT_NEAR(c[0], 2.5, 1e-12);
  EXPECT_NEAR(c[1], 2.5, 1e-12);
}

// Amplitude of a resampled sinusoid of frequency f_hz, away from the ends (the steady-state gain).
double Gain(double f_hz) {
  const std::vector<double> x = Sampled(500, 25.0, [&](double t) { return std::sin(2 * kPi * f_hz * t + 0.3); });
  const std::vector<double> y = ResampleBandLimited(x, 25.0, 0.0, 10.0, 200);
  double peak = 0;
  for (int k = 30; k < 170; ++k) peak = std::max(peak, std::abs(y[k]));
  return peak;
}

TEST(BandLimitedResampling, PassesVehicleMotionAndRejectsWhatWouldAlias) {
  EXPECT_NEAR(Gain(0.5), 1.0, 2e-3);
  EXPECT_NEAR(Gain(1.5), 1.0, 2e-3);
  // 9 Hz, 6 Hz and 11 Hz sampled at 10 Hz fold onto 1, 4 and 1 Hz at full amplitude; here below -60 dB.
  for (double f : {6.0, 9.0, 11.0}) EXPECT_LT(Gain(f), 1e-3) << f << " Hz";
}

TEST(BandLimitedResampling, RefusesTimesOutsideTheSignal) {
  EXPECT_THROW(ResampleBandLimited({1.0, 2.0}, 25.0, 0.0, 10.0, 2), std::invalid_argument);  // 0.1 s > 0.04 s
  EXPECT_THROW(ResampleBandLimited({}, 25.0, 0.0, 10.0, 1), std::invalid_argument);
}

// A recording of 60 m of two-lane carriageways at 25 Hz: markings at image y 2, 6, 10 (upper, travelling -x)
// and 14, 18, 22 (lower, travelling +x).
std::string RecordingMeta() {
  return "id,frameRate,locationId,speedLimit,month,weekDay,startTime,duration,totalDrivenDistance,totalDrivenTime,numVehicles,"
         "numCars,numTrucks,upperLaneMarkings,lowerLaneMarkings\n"
         "7,25,2,-1,09.2017,Tue,08:38,18.4,100,10,3,2,1,2.00;6.00;10.00,14.00;18.00;22.00\n";
}

std::string TracksMeta() {
  return "id,width,height,initialFrame,finalFrame,numFrames,class,drivingDirection,traveledDistance\n"
         "1,4.5,2.0,1,101,101,Car,2,100\n"
         "2,4.0,1.8,1,101,101,Car,2,100\n"
         "3,12.0,2.5,1,101,101,Truck,1,100\n";
}

const char* kTracksHeader =
    "frame,id,x,y,width,height,xVelocity,yVelocity,xAcceleration,yAcceleration,frontSightDistance,backSightDistance,dhw,thw,ttc,"
    "precedingXVelocity,precedingId,followingId,leftPrecedingId,leftAlongsideId,leftFollowingId,rightPrecedingId,rightAlongsideId,"
    "rightFollowingId,laneId\n";

std::string TrackRowText(int frame, int id, double x, double y, double w, double h, double vx, double vy, int preceding) {
  return std::to_string(frame) + "," + std::to_string(id) + "," + std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(w) + "," +
         std::to_string(h) + "," + std::to_string(vx) + "," + std::to_string(vy) + ",0,0,0,0,0,0,0,0," + std::to_string(preceding) +
         ",0,0,0,0,0,0,0,5\n";
}

// Vehicle 1 follows vehicle 2 in the lower lane between markings 18 and 22 (centre image y 20) at 20 m/s for
// 4 s; vehicle 1 leaves a gap of frames 51-52 (two tracks); vehicle 2 has a repeated frame 10; the truck 3
// travels -x at 25 m/s in the upper lane between 6 and 10.
std::string Tracks() {
  std::string text = kTracksHeader;
  for (int f = 1; f <= 101; ++f) {
    if (f == 51 || f == 52) continue;
    text += TrackRowText(f, 1, 10.0 + 20.0 * (f - 1) / 25.0, 19.0, 4.5, 2.0, 20.0, 0.0, 2);
  }
  for (int f = 1; f <= 101; ++f) {
    text += TrackRowText(f, 2, 40.0 + 20.0 * (f - 1) / 25.0, 19.1, 4.0, 1.8, 20.0, 0.0, 0);
    if (f == 10) text += TrackRowText(f, 2, 40.0 + 20.0 * (f - 1) / 25.0, 19.1, 4.0, 1.8, 20.0, 0.0, 0);
  }
  for (int f = 1; f <= 101; ++f) text += TrackRowText(f, 3, 150.0 - 25.0 * (f - 1) / 25.0, 6.75, 12.0, 2.5, -25.0, 0.0, 0);
  return text;
}

TEST(Highd, ConvertsEveryFieldToTheInteractionLayoutAt10Hz) {
  const HighdRecording rec = ParseHighd(Tracks(), "07_tracks.csv", TracksMeta(), "07_tracksMeta.csv", RecordingMeta(), "07_recordingMeta.csv");
  EXPECT_EQ(rec.meta.id, 7);
  EXPECT_EQ(rec.meta.upper_markings_m, (std::vector<double>{2, 6, 10}));
  const ConvertedScenario s = ConvertHighd(rec);
  EXPECT_EQ(s.name, "HIGHD_07");
  ASSERT_EQ(s.recordings.size(), 1u);
  const ConvertedRecording& r = s.recordings[0];
  EXPECT_EQ(r.summary["tracks"], 4);  // vehicle 1's two runs, 2, 3
  EXPECT_EQ(r.summary["split_at_frame_gaps"], 1);
  EXPECT_EQ(r.summary["identical_repeats_dropped"], 1);
  // Track 1 (vehicle 1, frames 1-50: 0..1.96 s) -> 10 Hz frames 1..20 (t = 0..1.9 s).
  std::vector<TrackRow> t1, t3, t4;
  for (const TrackRow& row : r.rows) {
    if (row.track_id == 1) t1.push_back(row);
    if (row.track_id == 3) t3.push_back(row);
    if (row.track_id == 4) t4.push_back(row);
  }
  ASSERT_EQ(t1.size(), 20u);
  EXPECT_EQ(t1[0].frame_id, 1);
  EXPECT_EQ(t1[0].timestamp_ms, 0);
  EXPECT_EQ(t1[19].frame_id, 20);
  EXPECT_NEAR(t1[0].x_m, 10.0 + 2.25, 1e-9);        // the box's centre: x + width / 2
  EXPECT_NEAR(t1[0].y_m, -(19.0 + 1.0), 1e-9);      // y = -(y + height / 2)
  EXPECT_NEAR(t1[7].x_m, 12.25 + 20.0 * 0.7, 1e-9);  // a linear motion is exact at any instant
  EXPECT_NEAR(t1[7].vx_mps, 20.0, 1e-9);
  EXPECT_EQ(t1[7].psi_rad, 0.0);
  EXPECT_NEAR(t1[0].length_m, 4.5, 1e-12);
  EXPECT_NEAR(t1[0].width_m, 2.0, 1e-12);
  EXPECT_EQ(t1[0].agent_type, "car");
  // The second run of vehicle 1 (frames 53-101: 2.08..4.0 s) starts at the next 10 Hz instant, 2.1 s.
  const TrackRow* second = nullptr;
  for (const TrackRow& row : r.rows) {
    if (row.track_id == 2 && second == nullptr) second = &row;
  }
  ASSERT_NE(second, nullptr);
  EXPECT_EQ(second->frame_id, 22);
  EXPECT_NEAR(second->x_m, 12.25 + 20.0 * 2.1, 1e-9);
  // Vehicle 2 (track 3) is vehicle 1's highD preceding vehicle.
  EXPECT_EQ(r.preceding_track_id[0], 3);
  // The truck (track 4) travels -x: heading pi, speed -25 m/s, its length from the meta file.
  ASSERT_EQ(t4.size(), 41u);
  EXPECT_NEAR(std::abs(t4[10].psi_rad), kPi, 1e-12);
  EXPECT_NEAR(t4[10].vx_mps, -25.0, 1e-9);
  EXPECT_NEAR(t4[10].x_m, 156.0 - 25.0, 1e-9);
  EXPECT_NEAR(t4[10].y_m, -(6.75 + 1.25), 1e-9);
  EXPECT_EQ(t4[0].agent_type, "truck");
  EXPECT_NEAR(t4[0].length_m, 12.0, 1e-12);
  // Lanelets: two per carriageway, oriented with the traffic, between the markings (map y = -image y).
  ASSERT_EQ(s.lanelets.size(), 4u);
  EXPECT_EQ(s.lanelet_ids, (std::set<long>{1001, 1002, 2001, 2002}));
  EXPECT_NEAR(s.lanes["upper_2"]["centre_y_m"].get<double>(), -8.0, 1e-12);
  EXPECT_NEAR(s.lanes["lower_2"]["centre_y_m"].get<double>(), -20.0, 1e-12);
  EXPECT_NEAR(s.lanes["lower_2"]["width_m"].get<double>(), 4.0, 1e-12);
  const OsmLanelet& lower = s.lanelets[3];
  const OsmWay& lower_left = s.ways[lower.left_way - 1];
  EXPECT_LT(lower_left.points_m[0].x(), lower_left.points_m[1].x());  // +x travel
  EXPECT_NEAR(lower_left.points_m[0].y(), -18.0, 1e-12);             // left of +x travel: the marking above
  const OsmLanelet& upper = s.lanelets[1];
  const OsmWay& upper_left = s.ways[upper.left_way - 1];
  EXPECT_GT(upper_left.points_m[0].x(), upper_left.points_m[1].x());  // -x travel
  EXPECT_NEAR(upper_left.points_m[0].y(), -10.0, 1e-12);             // left of -x travel: the marking below
}

void ExpectError(const std::string& tracks, const std::string& tracks_meta, const std::string& recording_meta, const std::string& needle) {
  try {
    ParseHighd(tracks, "t.csv", tracks_meta, "tm.csv", recording_meta, "rm.csv");
    ADD_FAILURE() << "accepted input, expected an error with '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Highd, MalformedInputNamesFileLineAndField) {
  const std::string row1 = TrackRowText(1, 1, 10, 19, 4.5, 2, 20, 0, 0), row2 = TrackRowText(2, 1, 10.8, 19, 4.5, 2, 20, 0, 0);
  const std::string tracks = std::string(kTracksHeader) + row1 + row2;
  EXPECT_NO_THROW(ParseHighd(tracks, "t.csv", TracksMeta(), "tm.csv", RecordingMeta(), "rm.csv"));
  ExpectError(std::string(kTracksHeader) + row2 + row1, TracksMeta(), RecordingMeta(), "t.csv:3: field 'frame': frame 1 after frame 2");
  ExpectError(std::string(kTracksHeader) + "1,1,10,19\n", TracksMeta(), RecordingMeta(), "t.csv:2: field 'row': has 4 fields, expected 25");
  std::string nan_row = row2;
  nan_row.replace(nan_row.find("10.8"), 9, "nan");
  ExpectError(std::string(kTracksHeader) + row1 + nan_row, TracksMeta(), RecordingMeta(), "t.csv:3: field 'x': value must be finite");
  ExpectError(std::string(kTracksHeader) + TrackRowText(1, 9, 10, 19, 4.5, 2, 20, 0, 0), TracksMeta(), RecordingMeta(),
              "t.csv:2: field 'id': track 9 is not in tm.csv");
  ExpectError(std::string(kTracksHeader) + row1 + TrackRowText(1, 2, 10, 19, 4, 1.8, 20, 0, 0) + row2, TracksMeta(), RecordingMeta(),
              "t.csv:4: field 'id': track 1 reappears (first at line 2)");
  ExpectError("frame,id,x,y,width,height,xVelocity,precedingId\n1,1,0,0,1,1,0,0\n", TracksMeta(), RecordingMeta(),
              "t.csv:1: field 'yVelocity': missing column");
  ExpectError(tracks, "id,width,height,class,drivingDirection\n1,4.5,2.0,Car,3\n", RecordingMeta(),
              "tm.csv:2: field 'drivingDirection': must be 1 or 2");
  ExpectError(tracks, TracksMeta(), "id,frameRate,locationId,upperLaneMarkings,lowerLaneMarkings\n7,25,2,2.0,14;18\n",
              "rm.csv:2: field 'upperLaneMarkings': needs at least two lane markings");
  ExpectError(tracks, TracksMeta(), "id,frameRate,locationId,upperLaneMarkings,lowerLaneMarkings\n7,0,2,2;6,14;18\n",
              "rm.csv:2: field 'frameRate': must be > 0");
}

}  // namespace
}  // namespace aida::interaction
