#include "interaction/ngsim_convert.h"

#include <fmt/core.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "core/error.h"
#include "core/finite_difference.h"

namespace aida::interaction {
namespace {

constexpr double kStep_s = 0.1;

const char* AgentType(int v_class) { return v_class == 1 ? "motorcycle" : v_class == 3 ? "truck" : "car"; }

std::string ScenarioName(const std::string& location) {
  std::string name = "NGSIM_";
  for (char c : location) name += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? static_cast<char>(std::toupper(c)) : '_';
  return name;
}

// The vehicle centre in the map frame: x = Local_Y less half the length (Local_* is the front centre), y = -Local_X.
std::pair<double, double> CentreOf(const NgsimRow& r) {
  return {kFeet_m * (r.local_y_ft - 0.5 * r.length_ft), -kFeet_m * r.local_x_ft};
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// One recording of one location: rows sorted, repeats removed, tracks split at frame gaps, converted.
ConvertedRecording ConvertRecording(std::vector<const NgsimRow*> rows, std::string name) {
  ConvertedRecording rec;
  rec.name = std::move(name);
  std::stable_sort(rows.begin(), rows.end(), [](const NgsimRow* a, const NgsimRow* b) {
    return std::tie(a->vehicle_id, a->frame_id) < std::tie(b->vehicle_id, b->frame_id);
  });
  long identical = 0, conflicting = 0, gaps = 0;
  std::vector<const NgsimRow*> kept;
  for (const NgsimRow* r : rows) {
    if (!kept.empty() && kept.back()->vehicle_id == r->vehicle_id && kept.back()->frame_id == r->frame_id) {
      const NgsimRow& k = *kept.back();
      const bool same = k.local_x_ft == r->local_x_ft && k.local_y_ft == r->local_y_ft && k.lane_id == r->lane_id &&
                        k.length_ft == r->length_ft && k.width_ft == r->width_ft;
      ++(same ? identical : conflicting);
      continue;
    }
    kept.push_back(r);
  }
  int track_id = 0;
  std::size_t begin = 0;
  std::set<int> vehicles;
  std::map<std::pair<int, int>, int> track_of;  // (Vehicle_ID, Frame_ID) -> converted track id
  while (begin < kept.size()) {
    std::size_t end = begin + 1;
    while (end < kept.size() && kept[end]->vehicle_id == kept[begin]->vehicle_id && kept[end]->frame_id == kept[end - 1]->frame_id + 1) ++end;
    if (end < kept.size() && kept[end]->vehicle_id == kept[begin]->vehicle_id) ++gaps;
    vehicles.insert(kept[begin]->vehicle_id);
    ++track_id;
    const int n = static_cast<int>(end - begin);
    std::vector<double> x(n), y(n), vx, vy;
    for (int i = 0; i < n; ++i) std::tie(x[i], y[i]) = CentreOf(*kept[begin + i]);
    CentralDifference(x, kStep_s, vx);
    CentralDifference(y, kStep_s, vy);
    for (int i = 0; i < n; ++i) {
      const NgsimRow& r = *kept[begin + i];
      TrackRow t;
      t.track_id = track_id;
      t.frame_id = r.frame_id;
      t.timestamp_ms = static_cast<std::int64_t>(r.frame_id) * 100;
      t.agent_type = AgentType(r.v_class);
      t.x_m = x[i];
      t.y_m = y[i];
      t.vx_mps = vx[i];
      t.vy_mps = vy[i];
      t.psi_rad = ConvertedHeading(t.vx_mps, t.vy_mps, 0.0);
      t.length_m = kFeet_m * r.length_ft;
      t.width_m = kFeet_m * r.width_ft;
      rec.rows.push_back(t);
      track_of[{r.vehicle_id, r.frame_id}] = track_id;
    }
    begin = end;
  }
  for (const NgsimRow* r : kept) {
    const auto it = r->preceding > 0 ? track_of.find({r->preceding, r->frame_id}) : track_of.end();
    rec.preceding_track_id.push_back(it == track_of.end() ? 0 : it->second);
  }
  rec.summary = {{"rows", rows.size()},        {"vehicle_ids", vehicles.size()}, {"tracks", track_id},
                 {"split_at_frame_gaps", gaps}, {"identical_repeats_dropped", identical},
                 {"conflicting_repeats_dropped", conflicting}};
  return rec;
}

// Straight lanelets per Lane_ID from the observed positions of `recordings` (see the header).
void BuildLanes(ConvertedScenario& s, const std::map<int, std::vector<std::pair<double, double>>>& xy_by_lane) {
  struct Lane {
    int id;
    double centre_y, x_min, x_max, left_y = 0, right_y = 0;
  };
  std::vector<Lane> lanes;
  for (const auto& [id, xy] : xy_by_lane) {
    if (xy.size() < 2) throw InputError({s.name, 0, "Lane_ID"}, fmt::format("lane {} has fewer than 2 frames: cannot build it", id));
    std::vector<double> ys;
    double x_min = 1e300, x_max = -1e300;
    for (const auto& [x, y] : xy) {
      ys.push_back(y);
      x_min = std::min(x_min, x);
      x_max = std::max(x_max, x);
    }
    lanes.push_back({id, Median(ys), x_min, x_max});
  }
  std::sort(lanes.begin(), lanes.end(), [](const Lane& a, const Lane& b) { return a.centre_y > b.centre_y; });  // left to right
  std::vector<double> spacing;
  for (std::size_t i = 0; i + 1 < lanes.size(); ++i) spacing.push_back(lanes[i].centre_y - lanes[i + 1].centre_y);
  const double typical = spacing.empty() ? 3.7 : Median(spacing);
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    lanes[i].left_y = i == 0 ? lanes[i].centre_y + 0.5 * typical : 0.5 * (lanes[i - 1].centre_y + lanes[i].centre_y);
    lanes[i].right_y = i + 1 == lanes.size() ? lanes[i].centre_y - 0.5 * typical : 0.5 * (lanes[i].centre_y + lanes[i + 1].centre_y);
  }
  for (const Lane& l : lanes) {
    AddStraightLanelet(s, std::to_string(l.id), 1000 + l.id, l.x_min, l.x_max, l.left_y, l.right_y, &l == &lanes.front(), &l == &lanes.back());
  }
}

}  // namespace

std::vector<ConvertedScenario> ConvertNgsim(const std::vector<NgsimFile>& files) {
  std::map<std::string, ConvertedScenario> by_location;
  std::map<std::string, std::map<int, std::vector<std::pair<double, double>>>> xy_by_lane;
  for (const NgsimFile& f : files) {
    std::vector<std::vector<const NgsimRow*>> rows_of(f.locations.size());
    for (const NgsimRow& r : f.rows) rows_of[r.location].push_back(&r);
    for (std::size_t l = 0; l < f.locations.size(); ++l) {
      if (rows_of[l].empty()) continue;
      ConvertedScenario& s = by_location[f.locations[l]];
      s.name = ScenarioName(f.locations[l]);
      for (const NgsimRow* r : rows_of[l]) xy_by_lane[f.locations[l]][r->lane_id].push_back(CentreOf(*r));
      ConvertedRecording rec = ConvertRecording(rows_of[l], fmt::format("vehicle_tracks_{:03d}", s.recordings.size()));
      rec.summary["source"] = f.source;
      s.recordings.push_back(std::move(rec));
    }
  }
  std::vector<ConvertedScenario> out;
  for (auto& [location, s] : by_location) {
    BuildLanes(s, xy_by_lane[location]);
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace aida::interaction
