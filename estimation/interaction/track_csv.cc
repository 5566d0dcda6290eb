#include "interaction/track_csv.h"

#include <array>
#include <charconv>
#include <cmath>
#include <unordered_map>

#include "core/atomic_file.h"
#include "core/error.h"

namespace aida::interaction {
namespace {

constexpr std::array<std::string_view, 11> kColumns = {"track_id", "frame_id", "timestamp_ms", "agent_type",
                                                       "x",        "y",        "vx",           "vy",
                                                       "psi_rad",  "length",   "width"};

class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  TrackFile Run() {
    TrackFile file;
    file.table.source = source_;
    ParseHeader();
    TrackTable& t = file.table;
    const std::size_t estimate = text_.size() / 64 + 1;
    for (auto* v : {&t.x_m, &t.y_m, &t.vx_mps, &t.vy_mps, &t.psi_rad, &t.length_m, &t.width_m}) v->reserve(estimate);
    t.track_id.reserve(estimate);
    t.frame_id.reserve(estimate);
    t.timestamp_ms.reserve(estimate);
    t.agent_type.reserve(estimate);
    t.line.reserve(estimate);
    std::unordered_map<std::string, int> type_index;
    while (pos_ < text_.size()) {
      ++line_;
      if (AtLineEnd()) {  // blank line: allowed only as trailing whitespace
        SkipLineEnd();
        continue;
      }
      field_ = 0;
      const int track = ParseInt("track_id");
      const int frame = ParseInt("frame_id");
      const std::int64_t stamp = ParseInt64("timestamp_ms");
      const std::string_view type = ParseText("agent_type");
      auto [it, inserted] = type_index.try_emplace(std::string(type), static_cast<int>(t.agent_type_names.size()));
      if (inserted) t.agent_type_names.emplace_back(type);
      t.track_id.push_back(track);
      t.frame_id.push_back(frame);
      t.timestamp_ms.push_back(stamp);
      t.agent_type.push_back(it->second);
      t.x_m.push_back(ParseDouble("x"));
      t.y_m.push_back(ParseDouble("y"));
      t.vx_mps.push_back(ParseDouble("vx"));
      t.vy_mps.push_back(ParseDouble("vy"));
      t.psi_rad.push_back(ParseDouble("psi_rad"));
      t.length_m.push_back(ParsePositive("length"));
      t.width_m.push_back(ParsePositive("width", /*last=*/true));
      t.line.push_back(line_);
      CheckOrder(file);
    }
    if (t.num_rows() > 0) CloseSegment(file, t.num_rows());
    return file;
  }

 private:
  [[noreturn]] void Fail(std::string_view field, const std::string& message) const {
    throw InputError({source_, line_, std::string(field)}, message);
  }

  bool AtLineEnd() const { return pos_ >= text_.size() || text_[pos_] == '\n' || text_[pos_] == '\r'; }
  void SkipLineEnd() {
    if (pos_ < text_.size() && text_[pos_] == '\r') ++pos_;
    if (pos_ < text_.size() && text_[pos_] == '\n') ++pos_;
  }

  void ParseHeader() {
    line_ = 1;
    const std::size_t end = text_.find('\n');
    std::string_view header = text_.substr(0, end);
    if (!header.empty() && header.back() == '\r') header.remove_suffix(1);
    if (header.size() >= 3 && header.substr(0, 3) == "\xEF\xBB\xBF") header.remove_prefix(3);  // UTF-8 BOM
    if (header.empty()) throw InputError({source_, 1, ""}, "empty file: expected header '" + std::string(kTrackCsvHeader) + "'");
    std::size_t start = 0;
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      const std::size_t comma = header.find(',', start);
      const std::string_view name = header.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
      if (name != kColumns[c]) {
        const std::string got = name.empty() && start > header.size() ? std::string("end of line") : "'" + std::string(name) + "'";
        throw InputError({source_, 1, std::string(kColumns[c])},
                         "header column " + std::to_string(c + 1) + " must be '" + std::string(kColumns[c]) +
                             "', found " + got + " (expected header '" + std::string(kTrackCsvHeader) + "')");
      }
      if (comma == std::string_view::npos) {
        if (c + 1 < kColumns.size()) {
          throw InputError({source_, 1, std::string(kColumns[c + 1])},
                           "header ends before column '" + std::string(kColumns[c + 1]) + "'");
        }
        start = header.size() + 1;
      } else {
        start = comma + 1;
      }
    }
    if (start <= header.size()) {
      throw InputError({source_, 1, ""}, "unexpected extra header columns '" + std::string(header.substr(start)) + "'");
    }
    pos_ = end == std::string_view::npos ? text_.size() : end + 1;
  }

  // The next field's text; checks the separator that follows (',' or end of line for the last field).
  std::string_view NextField(std::string_view name, bool last) {
    if (AtLineEnd() && field_ > 0) Fail(name, "missing field (line has only " + std::to_string(field_) + " of 11 fields)");
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != ',' && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
    const std::string_view value = text_.substr(start, pos_ - start);
    ++field_;
    if (last) {
      if (pos_ < text_.size() && text_[pos_] == ',') Fail(name, "too many fields (expected 11)");
      SkipLineEnd();
    } else {
      // The line ends after this field: the next column is the one missing.
      if (pos_ >= text_.size() || text_[pos_] != ',') {
        Fail(kColumns[static_cast<std::size_t>(field_)], "missing field (line has only " + std::to_string(field_) + " of 11 fields)");
      }
      ++pos_;
    }
    if (value.empty()) Fail(name, "empty value");
    return value;
  }

  template <typename Int>
  Int ParseInteger(std::string_view name) {
    const std::string_view v = NextField(name, false);
    Int out{};
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
    if (ec != std::errc() || end != v.data() + v.size()) Fail(name, "not an integer: '" + std::string(v) + "'");
    return out;
  }
  int ParseInt(std::string_view name) { return ParseInteger<int>(name); }
  std::int64_t ParseInt64(std::string_view name) { return ParseInteger<std::int64_t>(name); }

  std::string_view ParseText(std::string_view name) { return NextField(name, false); }

  double ParseDouble(std::string_view name, bool last = false) {
    const std::string_view v = NextField(name, last);
    double out = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
    if (ec != std::errc() || end != v.data() + v.size()) Fail(name, "not a number: '" + std::string(v) + "'");
    if (!std::isfinite(out)) Fail(name, "value must be finite, found '" + std::string(v) + "'");
    return out;
  }

  double ParsePositive(std::string_view name, bool last = false) {
    const double v = ParseDouble(name, last);
    if (!(v > 0)) Fail(name, "vehicle size must be positive, found " + std::to_string(v));
    return v;
  }

  void CheckOrder(TrackFile& file) {
    const TrackTable& t = file.table;
    const int row = t.num_rows() - 1;
    if (row == 0) {
      file.num_tracks = 1;
      return;
    }
    const int track = t.track_id[row], prev_track = t.track_id[row - 1];
    const int frame = t.frame_id[row], prev_frame = t.frame_id[row - 1];
    if (track < prev_track) {
      Fail("track_id", "rows must be sorted by track_id: " + std::to_string(track) + " after " + std::to_string(prev_track));
    }
    if (track > prev_track) {
      CloseSegment(file, row);
      ++file.num_tracks;
      return;
    }
    if (frame == prev_frame) Fail("frame_id", "duplicate (track_id, frame_id) = (" + std::to_string(track) + ", " + std::to_string(frame) + ")");
    if (frame < prev_frame) {
      Fail("frame_id", "rows of track " + std::to_string(track) + " must be sorted by frame_id: " + std::to_string(frame) + " after " + std::to_string(prev_frame));
    }
    const std::int64_t expected = t.timestamp_ms[row - 1] + kFramePeriod_ms * (frame - prev_frame);
    if (t.timestamp_ms[row] != expected) {
      Fail("timestamp_ms", "expected " + std::to_string(expected) + " ms (100 ms per frame after frame " +
                               std::to_string(prev_frame) + "), found " + std::to_string(t.timestamp_ms[row]));
    }
    if (frame > prev_frame + 1) {
      CloseSegment(file, row);
      ++file.num_gaps;
      ++next_segment_index_;
    }
  }

  // Ends the open segment at `row` (exclusive) and starts a new one there.
  void CloseSegment(TrackFile& file, int row) {
    const TrackTable& t = file.table;
    TrackSegment seg;
    seg.track_id = t.track_id[segment_begin_];
    seg.segment_index = next_segment_index_;
    seg.begin_row = segment_begin_;
    seg.end_row = row;
    file.segments.push_back(seg);
    if (row < t.num_rows() && t.track_id[row] != seg.track_id) next_segment_index_ = 0;
    segment_begin_ = row;
  }

  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  long line_ = 0;
  int field_ = 0;
  int segment_begin_ = 0;
  int next_segment_index_ = 0;
};

}  // namespace

TrackFile ParseTrackCsv(std::string_view text, const std::string& source) { return Parser(text, source).Run(); }

TrackFile ReadTrackCsv(const std::filesystem::path& path) {
  const std::string text = ReadWholeFile(path);
  return ParseTrackCsv(text, path.string());
}

}  // namespace aida::interaction
