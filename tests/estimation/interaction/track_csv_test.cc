#include "interaction/track_csv.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "test_util/synthetic_road.h"

namespace aida::interaction {
namespace {

using ::testing::HasSubstr;

const std::string kHeader = std::string(kTrackCsvHeader) + "\n";

// Expects ParseTrackCsv to throw an InputError whose message names the line and field and contains `text`.
void ExpectError(const std::string& csv, long line, const std::string& field, const std::string& text) {
  try {
    ParseTrackCsv(csv, "tracks.csv");
    FAIL() << "expected an InputError for:\n" << csv;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "tracks.csv");
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_EQ(e.where().field, field) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(text));
    EXPECT_THAT(e.what(), HasSubstr("tracks.csv:" + std::to_string(line)));
  }
}

TEST(TrackCsv, ReadsDevkitSample) {
  const TrackFile f = ReadTrackCsv(testing::TestData("interaction-devkit-sample/vehicle_tracks_000.csv"));
  EXPECT_EQ(f.table.num_rows(), 170);
  EXPECT_EQ(f.num_tracks, 2);
  EXPECT_EQ(f.num_gaps, 0);
  ASSERT_EQ(f.segments.size(), 2u);
  EXPECT_EQ(f.segments[0].num_frames(), 100);
  EXPECT_EQ(f.segments[1].track_id, 2);
  EXPECT_EQ(f.segments[1].num_frames(), 70);
  EXPECT_DOUBLE_EQ(f.table.psi_rad[100], 3.1415);
  EXPECT_EQ(f.table.agent_type_names[f.table.agent_type[0]], "car");
}

TEST(TrackCsv, AcceptsCrlfAndTrailingBlankLine) {
  const TrackFile f = ParseTrackCsv(std::string(kTrackCsvHeader) + "\r\n1,1,100,car,1,2,3,4,0.5,4,1.8\r\n\r\n", "t.csv");
  ASSERT_EQ(f.table.num_rows(), 1);
  EXPECT_DOUBLE_EQ(f.table.vy_mps[0], 4.0);
}

TEST(TrackCsv, RejectsWrongHeaderColumn) {
  ExpectError("track_id,frame_id,timestamp,agent_type,x,y,vx,vy,psi_rad,length,width\n", 1, "timestamp_ms",
              "must be 'timestamp_ms', found 'timestamp'");
}

TEST(TrackCsv, RejectsMissingHeaderColumn) {
  ExpectError("track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length\n", 1, "width",
              "header ends before column 'width'");
}

TEST(TrackCsv, RejectsExtraHeaderColumn) {
  ExpectError(std::string(kTrackCsvHeader) + ",extra\n", 1, "", "unexpected extra header columns 'extra'");
}

TEST(TrackCsv, RejectsEmptyFile) { ExpectError("", 1, "", "empty file"); }

TEST(TrackCsv, RejectsNonNumericValue) {
  ExpectError(kHeader + "1,1,100,car,1,abc,3,4,0,4,1.8\n", 2, "y", "not a number: 'abc'");
}

TEST(TrackCsv, RejectsTrailingGarbageInNumber) {
  ExpectError(kHeader + "1,1,100,car,1.5m,2,3,4,0,4,1.8\n", 2, "x", "not a number: '1.5m'");
}

TEST(TrackCsv, RejectsNonIntegerId) {
  ExpectError(kHeader + "1.5,1,100,car,1,2,3,4,0,4,1.8\n", 2, "track_id", "not an integer: '1.5'");
}

TEST(TrackCsv, RejectsNan) { ExpectError(kHeader + "1,1,100,car,1,2,nan,4,0,4,1.8\n", 2, "vx", "must be finite"); }

TEST(TrackCsv, RejectsInfinity) { ExpectError(kHeader + "1,1,100,car,1,2,3,-inf,0,4,1.8\n", 2, "vy", "must be finite"); }

TEST(TrackCsv, RejectsNegativeLength) {
  ExpectError(kHeader + "1,1,100,car,1,2,3,4,0,-4,1.8\n", 2, "length", "vehicle size must be positive");
}

TEST(TrackCsv, RejectsZeroWidth) {
  ExpectError(kHeader + "1,1,100,car,1,2,3,4,0,4,0\n", 2, "width", "vehicle size must be positive");
}

TEST(TrackCsv, RejectsEmptyField) { ExpectError(kHeader + "1,1,100,car,,2,3,4,0,4,1.8\n", 2, "x", "empty value"); }

// The error names the column that is missing, not the last one present.
TEST(TrackCsv, RejectsMissingField) {
  ExpectError(kHeader + "1,1,100,car,1,2,3,4,0,4\n", 2, "width", "missing field (line has only 10 of 11 fields)");
  ExpectError(kHeader + "1,1,100,car,1,2,3,4,0\n", 2, "length", "missing field (line has only 9 of 11 fields)");
  ExpectError(kHeader + "1,1,100\n", 2, "agent_type", "missing field");
}

TEST(TrackCsv, RejectsTooManyFields) {
  ExpectError(kHeader + "1,1,100,car,1,2,3,4,0,4,1.8,7\n", 2, "width", "too many fields");
}

TEST(TrackCsv, RejectsDuplicateTrackFrame) {
  ExpectError(kHeader + "1,1,100,car,1,2,3,4,0,4,1.8\n1,1,100,car,1,2,3,4,0,4,1.8\n", 3, "frame_id",
              "duplicate (track_id, frame_id) = (1, 1)");
}

TEST(TrackCsv, RejectsUnsortedTracks) {
  ExpectError(kHeader + "2,1,100,car,1,2,3,4,0,4,1.8\n1,2,200,car,1,2,3,4,0,4,1.8\n", 3, "track_id",
              "sorted by track_id: 1 after 2");
}

TEST(TrackCsv, RejectsUnsortedFrames) {
  ExpectError(kHeader + "1,2,200,car,1,2,3,4,0,4,1.8\n1,1,100,car,1,2,3,4,0,4,1.8\n", 3, "frame_id",
              "sorted by frame_id: 1 after 2");
}

TEST(TrackCsv, RejectsWrongFrameSpacing) {
  ExpectError(kHeader + "1,1,100,car,1,2,3,4,0,4,1.8\n1,2,250,car,1,2,3,4,0,4,1.8\n", 3, "timestamp_ms",
              "expected 200 ms");
}

TEST(TrackCsv, SplitsTrackAtFrameGap) {
  const TrackFile f = ParseTrackCsv(kHeader +
                                        "1,1,100,car,1,2,3,4,0,4,1.8\n1,2,200,car,1,2,3,4,0,4,1.8\n"
                                        "1,5,500,car,1,2,3,4,0,4,1.8\n1,6,600,car,1,2,3,4,0,4,1.8\n"
                                        "2,3,300,car,1,2,3,4,0,4,1.8\n",
                                    "t.csv");
  EXPECT_EQ(f.num_tracks, 2);
  EXPECT_EQ(f.num_gaps, 1);
  ASSERT_EQ(f.segments.size(), 3u);
  EXPECT_EQ(f.segments[0].num_frames(), 2);
  EXPECT_EQ(f.segments[1].segment_index, 1);
  EXPECT_EQ(f.segments[1].begin_row, 2);
  EXPECT_EQ(f.segments[1].num_frames(), 2);
  EXPECT_EQ(f.segments[2].track_id, 2);
  EXPECT_EQ(f.segments[2].segment_index, 0);
}

TEST(TrackCsv, MissingFileIsInputError) {
  EXPECT_THROW(ReadTrackCsv("/nonexistent/vehicle_tracks_000.csv"), InputError);
}

TEST(TrackCsv, WriterOutputReadsBack) {
  std::vector<TrackRow> rows = {{3, 7, 700, "truck", 1.25, -2.5, 3.125, 0.5, 0.25, 12.0, 2.5}};
  const TrackFile f = ParseTrackCsv(FormatTrackCsv(rows), "w.csv");
  ASSERT_EQ(f.table.num_rows(), 1);
  EXPECT_EQ(f.table.track_id[0], 3);
  EXPECT_EQ(f.table.agent_type_names[0], "truck");
  EXPECT_DOUBLE_EQ(f.table.vx_mps[0], 3.125);
  EXPECT_DOUBLE_EQ(f.table.length_m[0], 12.0);
}

}  // namespace
}  // namespace aida::interaction
