#include "interaction/highd_convert.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "interaction/band_limited_resampling.h"

namespace aida::interaction {
namespace {

constexpr double kMapMargin_m = 5.0;  // lanelets reach this far beyond the outermost observed centre

// A lane between two neighbouring markings of one carriageway, as lanelets (see the header).
void AddCarriageway(ConvertedScenario& s, const std::vector<double>& markings_image_y, bool towards_minus_x, double x_min, double x_max,
                    long first_lanelet, const char* name) {
  const std::size_t lanes = markings_image_y.size() - 1;
  for (std::size_t i = 0; i < lanes; ++i) {
    const double upper_y = -markings_image_y[i], lower_y = -markings_image_y[i + 1];  // map y of the two markings
    // Left of travel: +y when driving +x, -y when driving -x.
    const double left_y = towards_minus_x ? lower_y : upper_y, right_y = towards_minus_x ? upper_y : lower_y;
    const bool outer_upper = i == 0, outer_lower = i + 1 == lanes;
    AddStraightLanelet(s, fmt::format("{}_{}", name, i + 1), first_lanelet + static_cast<long>(i), towards_minus_x ? x_max : x_min,
                       towards_minus_x ? x_min : x_max, left_y, right_y, towards_minus_x ? outer_lower : outer_upper,
                       towards_minus_x ? outer_upper : outer_lower);
  }
}

}  // namespace

ConvertedScenario ConvertHighd(const HighdRecording& recording) {
  const double rate_hz = recording.meta.frame_rate_hz;
  ConvertedScenario s;
  s.name = fmt::format("HIGHD_{:02d}", recording.meta.id);
  ConvertedRecording out;
  out.name = "vehicle_tracks_000";

  // Repeats: rows are sorted by (id, frame), so a repeat follows its first.
  long identical = 0, conflicting = 0;
  std::vector<const HighdRow*> kept;
  for (const HighdRow& r : recording.rows) {
    if (!kept.empty() && kept.back()->id == r.id && kept.back()->frame == r.frame) {
      const HighdRow& k = *kept.back();
      const bool same = k.x_m == r.x_m && k.y_m == r.y_m && k.vx_mps == r.vx_mps && k.vy_mps == r.vy_mps && k.preceding_id == r.preceding_id;
      ++(same ? identical : conflicting);
      continue;
    }
    kept.push_back(&r);
  }

  // Tracks: runs of consecutive frames of one id.
  struct Run {
    int track_id;
    std::size_t begin, end;  // into kept
  };
  std::vector<Run> runs;
  std::map<std::pair<int, int>, int> track_of;  // (highD id, frame) -> converted track id
  long gaps = 0;
  for (std::size_t begin = 0; begin < kept.size();) {
    std::size_t end = begin + 1;
    while (end < kept.size() && kept[end]->id == kept[begin]->id && kept[end]->frame == kept[end - 1]->frame + 1) ++end;
    if (end < kept.size() && kept[end]->id == kept[begin]->id) ++gaps;
    runs.push_back({static_cast<int>(runs.size()) + 1, begin, end});
    for (std::size_t i = begin; i < end; ++i) track_of[{kept[i]->id, kept[i]->frame}] = runs.back().track_id;
    begin = end;
  }

  double x_min = 1e300, x_max = -1e300;
  long too_short = 0;
  for (const Run& run : runs) {
    const HighdRow& first = *kept[run.begin];
    const HighdTrackMeta& meta = recording.tracks.at(first.id);
    const std::size_t n = run.end - run.begin;
    std::vector<double> cx(n), cy(n), vx(n), vy(n);
    for (std::size_t i = 0; i < n; ++i) {
      const HighdRow& r = *kept[run.begin + i];
      cx[i] = r.x_m + 0.5 * r.box_width_m;
      cy[i] = -(r.y_m + 0.5 * r.box_height_m);
      vx[i] = r.vx_mps;
      vy[i] = -r.vy_mps;
      x_min = std::min(x_min, cx[i]);
      x_max = std::max(x_max, cx[i]);
    }
    // Output frames k (t = k / 10 s) within the track's span [t_first, t_last].
    const double t_first_s = (first.frame - 1) / rate_hz, t_last_s = (kept[run.end - 1]->frame - 1) / rate_hz;
    const long k_first = static_cast<long>(std::ceil(t_first_s * kConvertedRate_hz - 1e-9));
    const long k_last = static_cast<long>(std::floor(t_last_s * kConvertedRate_hz + 1e-9));
    const int count = static_cast<int>(k_last - k_first + 1);
    if (count <= 0) {
      ++too_short;
      continue;
    }
    const double offset_s = std::max(0.0, k_first / kConvertedRate_hz - t_first_s);
    const std::vector<double> x10 = ResampleBandLimited(cx, rate_hz, offset_s, kConvertedRate_hz, count);
    const std::vector<double> y10 = ResampleBandLimited(cy, rate_hz, offset_s, kConvertedRate_hz, count);
    const std::vector<double> vx10 = ResampleBandLimited(vx, rate_hz, offset_s, kConvertedRate_hz, count);
    const std::vector<double> vy10 = ResampleBandLimited(vy, rate_hz, offset_s, kConvertedRate_hz, count);
    const double road_rad = meta.driving_direction == 1 ? M_PI : 0.0;
    for (int k = 0; k < count; ++k) {
      const long frame10 = k_first + k;
      TrackRow t;
      t.track_id = run.track_id;
      t.frame_id = static_cast<int>(frame10 + 1);
      t.timestamp_ms = static_cast<std::int64_t>(frame10) * 100;
      t.agent_type = meta.vehicle_class == "Truck" ? "truck" : "car";
      t.x_m = x10[k];
      t.y_m = y10[k];
      t.vx_mps = vx10[k];
      t.vy_mps = vy10[k];
      t.psi_rad = ConvertedHeading(t.vx_mps, t.vy_mps, road_rad);
      t.length_m = meta.length_m;
      t.width_m = meta.width_m;
      out.rows.push_back(t);
      // highD's preceding vehicle at the nearest original frame of this track.
      const long nearest = std::clamp(std::lround(frame10 / kConvertedRate_hz * rate_hz) + 1, static_cast<long>(first.frame),
                                      static_cast<long>(kept[run.end - 1]->frame));
      const int preceding = kept[run.begin + static_cast<std::size_t>(nearest - first.frame)]->preceding_id;
      const auto it = preceding > 0 ? track_of.find({preceding, static_cast<int>(nearest)}) : track_of.end();
      out.preceding_track_id.push_back(it == track_of.end() ? 0 : it->second);
    }
  }
  out.summary = {{"rows", recording.rows.size()},
                 {"vehicle_ids", recording.tracks.size()},
                 {"tracks", runs.size() - static_cast<std::size_t>(too_short)},
                 {"split_at_frame_gaps", gaps},
                 {"identical_repeats_dropped", identical},
                 {"conflicting_repeats_dropped", conflicting},
                 {"tracks_shorter_than_an_output_frame", too_short},
                 {"frame_rate_hz", rate_hz},
                 {"output_rate_hz", kConvertedRate_hz},
                 {"location_id", recording.meta.location_id},
                 {"source", recording.source}};
  s.recordings.push_back(std::move(out));
  AddCarriageway(s, recording.meta.upper_markings_m, true, x_min - kMapMargin_m, x_max + kMapMargin_m, 1001, "upper");
  AddCarriageway(s, recording.meta.lower_markings_m, false, x_min - kMapMargin_m, x_max + kMapMargin_m, 2001, "lower");
  return s;
}

}  // namespace aida::interaction
