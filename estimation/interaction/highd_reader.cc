#include "interaction/highd_reader.h"

#include <fmt/core.h>

#include "core/atomic_file.h"
#include "core/delimited_text.h"
#include "core/error.h"

namespace aida::interaction {
namespace {

namespace fs = std::filesystem;

// A CSV file with a header: the header's columns for `names`, then each data row's fields.
class HeaderedCsv {
 public:
  HeaderedCsv(std::string_view text, std::string source, const std::vector<const char*>& names)
      : lines_(text), source_(std::move(source)), names_(names) {
    std::string_view header;
    if (!lines_.Next(header) || Trim(header).empty()) throw InputError({source_, 0, ""}, "empty file: no header");
    const std::vector<std::string_view> fields = SplitFields(header);
    num_fields_ = fields.size();
    columns_ = FindColumns(fields, names_, source_, 1);
  }
  // The next non-empty row's fields, in the order of `names`; false at the end.
  bool Next(std::vector<std::string_view>& out) {
    std::string_view line;
    while (lines_.Next(line)) {
      if (Trim(line).empty()) continue;
      const std::vector<std::string_view> fields = SplitFields(line);
      if (fields.size() != num_fields_) {
        throw InputError({source_, lines_.number(), "row"}, fmt::format("has {} fields, expected {}", fields.size(), num_fields_));
      }
      out.clear();
      for (std::size_t c : columns_) out.push_back(fields[c]);
      return true;
    }
    return false;
  }
  long line() const { return lines_.number(); }
  const std::string& source() const { return source_; }
  double Number(std::string_view text, std::size_t k) const { return NumberField(text, source_, line(), names_[k]); }
  int Integer(std::string_view text, std::size_t k) const { return IntegerField(text, source_, line(), names_[k]); }
  double Positive(std::string_view text, std::size_t k) const {
    const double v = Number(text, k);
    if (v <= 0) Fail(k, "must be > 0");
    return v;
  }
  [[noreturn]] void Fail(std::size_t k, const std::string& message) const { throw InputError({source_, line(), names_[k]}, message); }
  int AtLeast(std::string_view text, std::size_t k, int minimum) const {
    const int v = Integer(text, k);
    if (v < minimum) Fail(k, fmt::format("must be >= {}", minimum));
    return v;
  }

 private:
  LineReader lines_;
  std::string source_;
  std::vector<const char*> names_;
  std::vector<std::size_t> columns_;
  std::size_t num_fields_ = 0;
};

// "y1;y2;..." -> increasing numbers, at least two (one lane).
std::vector<double> LaneMarkings(std::string_view text, const HeaderedCsv& csv, std::size_t k) {
  std::vector<double> y;
  for (std::string_view part : SplitFields(text, ';')) y.push_back(csv.Number(part, k));
  if (y.size() < 2) csv.Fail(k, "needs at least two lane markings");
  for (std::size_t i = 1; i < y.size(); ++i) {
    if (y[i] <= y[i - 1]) csv.Fail(k, "lane markings must increase");
  }
  return y;
}

HighdRecordingMeta ParseRecordingMeta(std::string_view text, const std::string& source) {
  enum { kId, kFrameRate, kLocation, kUpper, kLower };
  HeaderedCsv csv(text, source, {"id", "frameRate", "locationId", "upperLaneMarkings", "lowerLaneMarkings"});
  std::vector<std::string_view> f;
  if (!csv.Next(f)) throw InputError({source, csv.line(), ""}, "no recording row");
  HighdRecordingMeta m;
  m.id = csv.AtLeast(f[kId], kId, 0);
  m.frame_rate_hz = csv.Positive(f[kFrameRate], kFrameRate);
  m.location_id = csv.AtLeast(f[kLocation], kLocation, 0);
  m.upper_markings_m = LaneMarkings(f[kUpper], csv, kUpper);
  m.lower_markings_m = LaneMarkings(f[kLower], csv, kLower);
  return m;
}

std::map<int, HighdTrackMeta> ParseTracksMeta(std::string_view text, const std::string& source) {
  enum { kId, kWidth, kHeight, kClass, kDirection };
  HeaderedCsv csv(text, source, {"id", "width", "height", "class", "drivingDirection"});
  std::map<int, HighdTrackMeta> tracks;
  std::vector<std::string_view> f;
  while (csv.Next(f)) {
    const int id = csv.AtLeast(f[kId], kId, 1);
    HighdTrackMeta t;
    t.length_m = csv.Positive(f[kWidth], kWidth);
    t.width_m = csv.Positive(f[kHeight], kHeight);
    t.vehicle_class = std::string(f[kClass]);
    t.driving_direction = csv.Integer(f[kDirection], kDirection);
    if (t.driving_direction != 1 && t.driving_direction != 2) csv.Fail(kDirection, "must be 1 or 2");
    if (!tracks.emplace(id, t).second) csv.Fail(kId, fmt::format("track {} listed twice", id));
  }
  if (tracks.empty()) throw InputError({source, csv.line(), ""}, "no tracks");
  return tracks;
}

}  // namespace

HighdRecording ParseHighd(std::string_view tracks, const std::string& tracks_source, std::string_view tracks_meta,
                          const std::string& tracks_meta_source, std::string_view recording_meta, const std::string& recording_meta_source) {
  HighdRecording r;
  r.source = tracks_source;
  r.meta = ParseRecordingMeta(recording_meta, recording_meta_source);
  r.tracks = ParseTracksMeta(tracks_meta, tracks_meta_source);
  enum { kFrame, kId, kX, kY, kWidth, kHeight, kVx, kVy, kPreceding };
  HeaderedCsv csv(tracks, tracks_source, {"frame", "id", "x", "y", "width", "height", "xVelocity", "yVelocity", "precedingId"});
  std::vector<std::string_view> f;
  std::map<int, long> first_line_of;  // ids already seen, for "reappears after another id"
  while (csv.Next(f)) {
    HighdRow row;
    row.line = csv.line();
    row.frame = csv.AtLeast(f[kFrame], kFrame, 1);
    row.id = csv.AtLeast(f[kId], kId, 1);
    row.x_m = csv.Number(f[kX], kX);
    row.y_m = csv.Number(f[kY], kY);
    row.box_width_m = csv.Positive(f[kWidth], kWidth);
    row.box_height_m = csv.Positive(f[kHeight], kHeight);
    row.vx_mps = csv.Number(f[kVx], kVx);
    row.vy_mps = csv.Number(f[kVy], kVy);
    row.preceding_id = csv.AtLeast(f[kPreceding], kPreceding, 0);
    if (r.tracks.count(row.id) == 0) {
      throw InputError({tracks_source, row.line, "id"}, fmt::format("track {} is not in {}", row.id, tracks_meta_source));
    }
    if (!r.rows.empty()) {
      const HighdRow& previous = r.rows.back();
      if (row.id == previous.id && row.frame < previous.frame) {
        throw InputError({tracks_source, row.line, "frame"}, fmt::format("frame {} after frame {} of track {}: rows must be sorted", row.frame,
                                                                         previous.frame, row.id));
      }
      if (row.id != previous.id && first_line_of.count(row.id) > 0) {
        throw InputError({tracks_source, row.line, "id"}, fmt::format("track {} reappears (first at line {}): rows must be grouped by id",
                                                                      row.id, first_line_of[row.id]));
      }
    }
    first_line_of.emplace(row.id, row.line);
    r.rows.push_back(row);
  }
  if (r.rows.empty()) throw InputError({tracks_source, csv.line(), ""}, "no trajectory rows");
  return r;
}

HighdRecording ReadHighd(const fs::path& tracks_csv) {
  const std::string name = tracks_csv.filename().string();
  const std::string suffix = "_tracks.csv";
  if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
    throw InputError({tracks_csv.string(), 0, ""}, "expected a highD NN_tracks.csv file");
  }
  const std::string prefix = name.substr(0, name.size() - suffix.size());
  const fs::path tracks_meta = tracks_csv.parent_path() / (prefix + "_tracksMeta.csv");
  const fs::path recording_meta = tracks_csv.parent_path() / (prefix + "_recordingMeta.csv");
  for (const fs::path& p : {tracks_csv, tracks_meta, recording_meta}) {
    if (!fs::is_regular_file(p)) throw InputError({p.string(), 0, ""}, "cannot open (a highD recording is NN_tracks.csv, NN_tracksMeta.csv, NN_recordingMeta.csv)");
  }
  return ParseHighd(ReadWholeFile(tracks_csv), tracks_csv.string(), ReadWholeFile(tracks_meta), tracks_meta.string(),
                    ReadWholeFile(recording_meta), recording_meta.string());
}

}  // namespace aida::interaction
