#include "preprocess/preprocess.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>

#include "core/error.h"
#include "core/progress.h"
#include "features/car_following_features.h"
#include "preprocess/merge_classifier.h"
#include "preprocess/vehicle_split.h"

namespace aida::preprocess {
namespace {

using geometry::CartesianState;
using geometry::FrenetState;
using geometry::Point;
using Row = std::array<double, kNumColumns>;

using features::kStep_s;

// A maximal run of car-following frames of one ego behind one lead in one lane and group.
struct Candidate {
  int recording = 0, track_id = 0, track_segment = 0, lead_track_id = 0, lane = 0;
  std::string group, agent_type, lead_agent_type;
  double ego_length_m = 0, ego_width_m = 0, lead_length_m = 0, lead_width_m = 0;
  std::vector<Row> rows;
  std::vector<char> merging;  // per row, set by the merge filter
};

CartesianState StateOfRow(const interaction::TrackTable& t, int r) {
  // Speed is |(vx, vy)| along psi: the heading defines the direction of travel (as in the reference code);
  // the devkit's own test file gives vx > 0 for a car heading west.
  return {t.x_m[r], t.y_m[r], t.psi_rad[r], std::hypot(t.vx_mps[r], t.vy_mps[r])};
}

// Per track segment: split into runs of successive lanelets and pick one lane per run.
// Outputs lane_of_row (-1 where no lanelet) and run_of_row (a new id at every lane change).
int AssignLanes(const LaneNetwork& net, const interaction::TrackFile& file, const std::vector<int>& lanelet_of_row,
                std::vector<int>& lane_of_row, std::vector<int>& run_of_row) {
  lane_of_row.assign(file.table.num_rows(), -1);
  run_of_row.assign(file.table.num_rows(), -1);
  int next_run = 0, lane_changes = 0;
  for (const auto& seg : file.segments) {
    int run_begin = -1;
    std::vector<int> candidates;
    int prev_lanelet = -1;
    auto close_run = [&](int end) {
      if (run_begin < 0) return;
      for (int r = run_begin; r < end; ++r) {
        lane_of_row[r] = candidates.front();
        run_of_row[r] = next_run;
      }
      ++next_run;
      run_begin = -1;
    };
    for (int r = seg.begin_row; r < seg.end_row; ++r) {
      const int l = lanelet_of_row[r];
      if (l < 0) {
        close_run(r);
        prev_lanelet = -1;
        continue;
      }
      if (run_begin >= 0 && l != prev_lanelet) {
        std::vector<int> kept;
        if (net.IsSuccessor(prev_lanelet, l)) {
          for (int lane : candidates) {
            if (net.LaneContains(lane, l)) kept.push_back(lane);
          }
        }
        if (kept.empty()) {
          close_run(r);
          ++lane_changes;
        } else {
          candidates = std::move(kept);
        }
      }
      if (run_begin < 0) {
        run_begin = r;
        candidates = net.lanes_of(l);
      }
      prev_lanelet = l;
    }
    close_run(seg.end_row);
  }
  return lane_changes;
}

// Frenet state of every row on its own lane, and its lead: per frame and lane, every vehicle whose lanelet
// lies in the lane is placed at its centre's s on that lane (its own state when the lane is its own, else
// a projection), sorted; an ego's lead is the next vehicle ahead. O(n log n) per frame.
void FindLeads(const LaneNetwork& net, const interaction::TrackTable& t, const std::vector<int>& lanelet_of_row,
               const std::vector<int>& lane_of_row, std::vector<FrenetState>& state_of_row, std::vector<int>& lead_of_row) {
  const int n = t.num_rows();
  state_of_row.assign(n, FrenetState{});
  lead_of_row.assign(n, -1);
  for (int r = 0; r < n; ++r) {
    if (lane_of_row[r] >= 0) state_of_row[r] = net.lanes()[lane_of_row[r]].path.ToFrenet(StateOfRow(t, r));
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return t.frame_id[a] < t.frame_id[b]; });
  std::vector<int> ego_lanes;
  std::vector<std::pair<double, int>> placed;  // (s on the lane, row)
  for (int begin = 0; begin < n;) {
    int end = begin;
    while (end < n && t.frame_id[order[end]] == t.frame_id[order[begin]]) ++end;
    ego_lanes.clear();
    for (int k = begin; k < end; ++k) {
      if (lane_of_row[order[k]] >= 0) ego_lanes.push_back(lane_of_row[order[k]]);
    }
    std::sort(ego_lanes.begin(), ego_lanes.end());
    ego_lanes.erase(std::unique(ego_lanes.begin(), ego_lanes.end()), ego_lanes.end());
    for (int lane : ego_lanes) {
      const geometry::FrenetPath& path = net.lanes()[lane].path;
      placed.clear();
      for (int k = begin; k < end; ++k) {
        const int j = order[k];
        if (lanelet_of_row[j] < 0 || !net.LaneContains(lane, lanelet_of_row[j])) continue;
        const double s = lane_of_row[j] == lane ? state_of_row[j].s_m : path.Project(Point(t.x_m[j], t.y_m[j])).foot.s_m;
        placed.emplace_back(s, j);
      }
      std::sort(placed.begin(), placed.end());
      for (std::size_t i = 0; i < placed.size(); ++i) {
        const int ego = placed[i].second;
        if (lane_of_row[ego] != lane) continue;
        std::size_t next = i + 1;
        while (next < placed.size() && placed[next].first <= placed[i].first) ++next;  // strictly ahead
        if (next < placed.size()) lead_of_row[ego] = placed[next].second;
      }
    }
    begin = end;
  }
}

// Central difference of one column over rows [begin, end) (one-sided at the ends), as numpy.gradient.
void Differentiate(const std::vector<Row>& rows, int begin, int end, int value_column, std::vector<double>& out) {
  const int n = end - begin;
  out.assign(n, 0.0);
  if (n < 2) return;
  for (int t = 0; t < n; ++t) {
    const int a = std::max(0, t - 1), b = std::min(n - 1, t + 1);
    out[t] = (rows[begin + b][value_column] - rows[begin + a][value_column]) / (kStep_s * (b - a));
  }
}

MergeFeatures MergeFeaturesOf(const Row& row, double d_ddot) {
  MergeFeatures f;
  f << std::abs(row[kEgoD]), std::abs(row[kEgoDDot]), std::abs(d_ddot), std::abs(row[kEgoHeadingError]);
  return f;
}

struct Counters {
  std::array<long, static_cast<int>(DropReason::kCount)> dropped{};
  long lane_changes = 0, lead_changes = 0;
  std::vector<long> frames_per_lane;  // ego frames matched to each lane
  void Drop(DropReason reason, long n = 1) { dropped[static_cast<int>(reason)] += n; }
};

// Pass 1 for one recording: lane matching, Frenet states, lead, features; candidates appended.
void ExtractCandidates(const LaneNetwork& net, const ScenarioConfig& config, const Recording& rec, int rec_index,
                       const PreprocessOptions& options, std::vector<Candidate>& out, Counters& counters) {
  const interaction::TrackTable& t = rec.tracks.table;
  const int n = t.num_rows();
  std::vector<int> lanelet_of_row(n, -1);
  std::vector<Point> scratch_a, scratch_b;
  for (int r = 0; r < n; ++r) {
    const auto box = geometry::OrientedBoxCorners(Point(t.x_m[r], t.y_m[r]), t.psi_rad[r], t.length_m[r], t.width_m[r]);
    lanelet_of_row[r] = net.MatchBox(box, scratch_a, scratch_b).lanelet;
  }
  std::vector<int> lane_of_row, run_of_row;
  counters.lane_changes += AssignLanes(net, rec.tracks, lanelet_of_row, lane_of_row, run_of_row);
  std::vector<std::string> group_of_lanelet(net.map().lanelets.size());
  for (std::size_t l = 0; l < group_of_lanelet.size(); ++l) group_of_lanelet[l] = config.GroupOf(net.map().lanelets[l].id);

  std::vector<FrenetState> state_of_row;
  std::vector<int> lead_of_row;
  FindLeads(net, t, lanelet_of_row, lane_of_row, state_of_row, lead_of_row);
  for (const auto& seg : rec.tracks.segments) {
    Candidate* open = nullptr;
    int open_run = -1;
    for (int r = seg.begin_row; r < seg.end_row; ++r) {
      const int lane = lane_of_row[r];
      if (lane < 0) {
        counters.Drop(DropReason::kNoLane);
        open = nullptr;
        continue;
      }
      ++counters.frames_per_lane[lane];
      const std::string& group = group_of_lanelet[lanelet_of_row[r]];
      if (group.empty()) {
        counters.Drop(DropReason::kLaneNotInGroup);
        open = nullptr;
        continue;
      }
      const int lead = lead_of_row[r];
      if (lead < 0) {
        counters.Drop(DropReason::kNoLead);
        open = nullptr;
        continue;
      }
      const geometry::FrenetPath& path = net.lanes()[lane].path;
      const FrenetState& ego = state_of_row[r];
      const FrenetState lead_state = lane_of_row[lead] == lane ? state_of_row[lead] : path.ToFrenet(StateOfRow(t, lead));
      const features::CarFollowingObservation obs = features::ObserveLead(
          ego.s_m, ego.s_dot_mps, t.length_m[r], lead_state.s_m, lead_state.s_dot_mps, t.length_m[lead], t.width_m[lead]);
      if (obs.gap_m > options.max_lead_gap_m) {
        counters.Drop(DropReason::kLeadBeyondRange);
        open = nullptr;
        continue;
      }
      if (obs.gap_m <= 0) {
        counters.Drop(DropReason::kNonPositiveGap);
        open = nullptr;
        continue;
      }
      const int lead_track = t.track_id[lead];
      if (open && (open_run != run_of_row[r] || open->lead_track_id != lead_track || open->group != group)) {
        if (open_run == run_of_row[r] && open->lead_track_id != lead_track) ++counters.lead_changes;
        open = nullptr;
      }
      if (!open) {
        Candidate c;
        c.recording = rec_index;
        c.track_id = t.track_id[r];
        c.track_segment = seg.segment_index;
        c.lead_track_id = lead_track;
        c.lane = lane;
        c.group = group;
        c.agent_type = t.agent_type_names[t.agent_type[r]];
        c.lead_agent_type = t.agent_type_names[t.agent_type[lead]];
        c.ego_length_m = t.length_m[r];
        c.ego_width_m = t.width_m[r];
        c.lead_length_m = t.length_m[lead];
        c.lead_width_m = t.width_m[lead];
        c.rows.reserve(seg.end_row - r);  // at most the rest of the track segment
        out.push_back(std::move(c));
        open = &out.back();
        open_run = run_of_row[r];
      }
      const CartesianState ego_xy = StateOfRow(t, r), lead_xy = StateOfRow(t, lead);
      Row row{};
      row[kTimeMs] = static_cast<double>(t.timestamp_ms[r]);
      row[kEgoX] = ego_xy.x_m;
      row[kEgoY] = ego_xy.y_m;
      row[kEgoYaw] = ego_xy.yaw_rad;
      row[kEgoSpeed] = ego_xy.speed_mps;
      row[kEgoS] = ego.s_m;
      row[kEgoD] = ego.d_m;
      row[kEgoSDot] = ego.s_dot_mps;
      row[kEgoDDot] = ego.d_dot_mps;
      row[kEgoHeadingError] = ego.heading_error_rad;
      row[kLeadX] = lead_xy.x_m;
      row[kLeadY] = lead_xy.y_m;
      row[kLeadYaw] = lead_xy.yaw_rad;
      row[kLeadSpeed] = lead_xy.speed_mps;
      row[kLeadS] = lead_state.s_m;
      row[kLeadD] = lead_state.d_m;
      row[kLeadSDot] = lead_state.s_dot_mps;
      row[kLeadDDot] = lead_state.d_dot_mps;
      row[kGap] = obs.gap_m;
      row[kRelSpeed] = obs.rel_speed_mps;
      row[kTauInv] = obs.tau_inv_per_s;
      row[kSpeed] = obs.speed_mps;
      open->rows.push_back(row);
    }
  }
}

// Heuristic labels and classifier: marks Candidate::merging. Returns the classifier summary.
nlohmann::json FilterMerges(std::vector<Candidate>& candidates, const PreprocessOptions& options) {
  std::vector<MergeFeatures> features;
  std::vector<int> labels;
  std::vector<std::pair<int, int>> where;  // (candidate, row) of each head/tail frame
  std::vector<double> d_ddot;
  std::size_t num_edge_frames = 0;
  for (const Candidate& cand : candidates) num_edge_frames += 2 * static_cast<std::size_t>(std::ceil(options.merge_head_tail_fraction * cand.rows.size()));
  features.reserve(num_edge_frames);
  labels.reserve(num_edge_frames);
  where.reserve(num_edge_frames);
  for (int c = 0; c < static_cast<int>(candidates.size()); ++c) {
    Candidate& cand = candidates[c];
    const int n = static_cast<int>(cand.rows.size());
    cand.merging.assign(n, 0);
    if (!options.merge_filter) continue;
    Differentiate(cand.rows, 0, n, kEgoDDot, d_ddot);
    const int edge = static_cast<int>(std::ceil(options.merge_head_tail_fraction * n));
    const bool head_merges = std::abs(cand.rows.front()[kEgoD]) > options.merge_offset_m;
    const bool tail_merges = std::abs(cand.rows.back()[kEgoD]) > options.merge_offset_m;
    for (int r = 0; r < n; ++r) {
      const bool in_head = r < edge, in_tail = r >= n - edge;
      if (!in_head && !in_tail) continue;
      features.push_back(MergeFeaturesOf(cand.rows[r], d_ddot[r]));
      labels.push_back((in_head && head_merges) || (in_tail && tail_merges));
      where.emplace_back(c, r);
    }
  }
  const MergeClassifier model = FitMergeClassifier(features, labels);
  long positives = 0, predicted = 0;
  for (std::size_t i = 0; i < features.size(); ++i) {
    positives += labels[i];
    const bool merging = model.fitted ? model.Probability(features[i]) > 0.5 : labels[i] != 0;
    predicted += merging;
    candidates[where[i].first].merging[where[i].second] = merging;
  }
  return {{"enabled", options.merge_filter},
          {"head_tail_frames", features.size()},
          {"heuristic_merging_frames", positives},
          {"classified_merging_frames", predicted},
          {"fitted", model.fitted},
          {"converged", model.converged},
          {"iterations", model.num_iterations},
          {"weights_abs_d_abs_d_dot_abs_d_ddot_abs_heading_error",
           {model.weights[0], model.weights[1], model.weights[2], model.weights[3]}},
          {"bias", model.bias},
          {"decision", model.fitted ? "classifier p > 0.5" : "heuristic labels (only one class present)"}};
}

Episode MakeEpisode(const Candidate& c, const std::vector<Recording>& recordings, int begin, int end) {
  Episode e;
  e.recording = recordings[c.recording].name;
  e.track_id = c.track_id;
  e.track_segment = c.track_segment;
  e.lead_track_id = c.lead_track_id;
  e.lane = c.lane;
  e.group = c.group;
  e.agent_type = c.agent_type;
  e.lead_agent_type = c.lead_agent_type;
  e.ego_length_m = c.ego_length_m;
  e.ego_width_m = c.ego_width_m;
  e.lead_length_m = c.lead_length_m;
  e.lead_width_m = c.lead_width_m;
  std::vector<double> accel;
  Differentiate(c.rows, begin, end, kEgoSDot, accel);
  e.steps.resize(end - begin, kNumColumns);
  for (int t = 0; t < end - begin; ++t) {
    for (int k = 0; k < kNumColumns; ++k) e.steps(t, k) = c.rows[begin + t][k];
    e.steps(t, kAccel) = accel[t];
  }
  return e;
}

nlohmann::json SummariseEpisodes(const Dataset& dataset) {
  nlohmann::json groups = nlohmann::json::object();
  for (const Episode& e : dataset.episodes) {
    nlohmann::json& g = groups[e.group][SplitName(e.split)];
    if (g.is_null()) g = {{"episodes", 0}, {"steps", 0}};
    g["episodes"] = g["episodes"].get<long>() + 1;
    g["steps"] = g["steps"].get<long>() + e.num_steps();
  }
  for (auto& [name, splits] : groups.items()) {
    for (auto& [split, g] : splits.items()) {
      g["mean_length_s"] = 0.1 * g["steps"].get<double>() / g["episodes"].get<double>();
    }
  }
  const std::array<int, 5> columns = {kGap, kRelSpeed, kTauInv, kSpeed, kAccel};
  nlohmann::json ranges = nlohmann::json::object();
  for (int c : columns) {
    double lo = 1e300, hi = -1e300, sum = 0;
    long count = 0;
    for (const Episode& e : dataset.episodes) {
      lo = std::min(lo, e.steps.col(c).minCoeff());
      hi = std::max(hi, e.steps.col(c).maxCoeff());
      sum += e.steps.col(c).sum();
      count += e.num_steps();
    }
    ranges[ColumnNames()[c]] = count ? nlohmann::json{{"min", lo}, {"max", hi}, {"mean", sum / count}} : nlohmann::json{};
  }
  return {{"by_group", groups}, {"feature_ranges", ranges}};
}

// The achieved split of the split group: vehicles, episodes and steps per side and the train shares (the
// target is by episode; whole vehicles and the test-length rule move it).
nlohmann::json SummariseSplit(const Dataset& dataset, const std::string& split_group, double train_fraction) {
  std::set<VehicleKey> vehicles[2];
  long episodes[2] = {0, 0}, steps[2] = {0, 0};
  for (const Episode& e : dataset.episodes) {
    if (e.group != split_group) continue;
    const int side = e.split == Split::kTrain ? 0 : 1;
    vehicles[side].insert({e.recording, e.track_id});
    ++episodes[side];
    steps[side] += e.num_steps();
  }
  const auto share = [](long train, long test) { return train + test > 0 ? static_cast<double>(train) / static_cast<double>(train + test) : 0.0; };
  return {{"rule", "by vehicle (recording, track id)"},
          {"group", split_group},
          {"target_train_fraction", train_fraction},
          {"train", {{"vehicles", vehicles[0].size()}, {"episodes", episodes[0]}, {"steps", steps[0]}}},
          {"test", {{"vehicles", vehicles[1].size()}, {"episodes", episodes[1]}, {"steps", steps[1]}}},
          {"train_share_episodes", share(episodes[0], episodes[1])},
          {"train_share_steps", share(steps[0], steps[1])}};
}

}  // namespace

const char* DropReasonName(DropReason reason) {
  static const char* names[] = {"no_lane",         "lane_not_in_group",  "no_lead",
                                "lead_beyond_range", "non_positive_gap", "merge_classifier",
                                "episode_too_short", "test_episode_too_short"};
  return names[static_cast<int>(reason)];
}

PreprocessResult Preprocess(const LaneNetwork& network, const ScenarioConfig& config,
                            const std::vector<Recording>& recordings, const PreprocessOptions& options) {
  Counters counters;
  counters.frames_per_lane.assign(network.lanes().size(), 0);
  std::vector<Candidate> candidates;
  long total_rows = 0, total_tracks = 0, total_gaps = 0;
  for (const auto& r : recordings) total_rows += r.tracks.table.num_rows();
  {
    Progress progress("preprocess", total_rows, "frames", options.progress);
    long done = 0;
    for (int i = 0; i < static_cast<int>(recordings.size()); ++i) {
      ExtractCandidates(network, config, recordings[i], i, options, candidates, counters);
      total_tracks += recordings[i].tracks.num_tracks;
      total_gaps += recordings[i].tracks.num_gaps;
      done += recordings[i].tracks.table.num_rows();
      progress.Update(done);
    }
  }
  const nlohmann::json merge_summary = FilterMerges(candidates, options);

  // Pieces between merging frames, by length rule, then the seeded split of the split group.
  Dataset dataset;
  std::vector<Episode> split_pool;
  for (Candidate& c : candidates) {
    const int n = static_cast<int>(c.rows.size());
    for (int b = 0; b < n;) {
      if (c.merging[b]) {
        counters.Drop(DropReason::kMergeClassifier);
        ++b;
        continue;
      }
      int e = b;
      while (e < n && !c.merging[e]) ++e;
      const int length = e - b;
      const bool split_group = c.group == config.split_group;
      const int minimum = split_group ? options.min_train_steps : options.min_other_test_steps;
      if (length < minimum) {
        counters.Drop(DropReason::kEpisodeTooShort, length);
      } else if (split_group) {
        split_pool.push_back(MakeEpisode(c, recordings, b, e));
      } else {
        dataset.episodes.push_back(MakeEpisode(c, recordings, b, e));
      }
      b = e;
    }
    std::vector<Row>().swap(c.rows);  // release as we go: rows are the largest buffer
  }
  SplitByVehicle(split_pool, options.train_fraction, options.seed);
  std::vector<Episode> kept;
  for (Episode& e : split_pool) {
    if (e.split == Split::kTest && e.num_steps() < options.min_split_test_steps) {
      counters.Drop(DropReason::kTestEpisodeTooShort, e.num_steps());
      continue;
    }
    kept.push_back(std::move(e));
  }
  kept.insert(kept.end(), std::make_move_iterator(dataset.episodes.begin()), std::make_move_iterator(dataset.episodes.end()));
  dataset.episodes = std::move(kept);
  for (int i = 0; i < static_cast<int>(dataset.episodes.size()); ++i) dataset.episodes[i].id = i;

  for (const Lane& lane : network.lanes()) {
    DatasetLane l;
    l.id = lane.id;
    for (int lanelet : lane.lanelets) l.lanelet_ids.push_back(network.map().lanelets[lanelet].id);
    l.centreline_m = lane.path.knots();
    dataset.lanes.push_back(std::move(l));
  }

  long kept_frames = 0;
  for (const Episode& e : dataset.episodes) kept_frames += e.num_steps();
  nlohmann::json dropped = nlohmann::json::object();
  long dropped_total = 0;
  for (int k = 0; k < static_cast<int>(DropReason::kCount); ++k) {
    dropped[DropReasonName(static_cast<DropReason>(k))] = counters.dropped[k];
    dropped_total += counters.dropped[k];
  }
  AIDA_ASSERT(kept_frames + dropped_total == total_rows, "every frame is kept or dropped exactly once");
  nlohmann::json summary = SummariseEpisodes(dataset);
  summary["recordings"] = recordings.size();
  summary["tracks"] = total_tracks;
  summary["track_gaps"] = total_gaps;
  summary["frames"] = total_rows;
  summary["frames_kept"] = kept_frames;
  summary["frames_dropped"] = dropped;
  summary["lane_changes"] = counters.lane_changes;
  summary["lead_changes"] = counters.lead_changes;
  summary["episodes"] = dataset.episodes.size();
  summary["lanes"] = network.lanes().size();
  nlohmann::json per_lane = nlohmann::json::object();
  for (std::size_t l = 0; l < network.lanes().size(); ++l) per_lane[network.lanes()[l].id] = counters.frames_per_lane[l];
  summary["frames_by_lane"] = per_lane;
  summary["merge_classifier"] = merge_summary;
  summary["split"] = SummariseSplit(dataset, config.split_group, options.train_fraction);
  return {std::move(dataset), std::move(summary)};
}

}  // namespace aida::preprocess
