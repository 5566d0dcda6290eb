#include "preprocess/lane_network.h"

#include <algorithm>
#include <functional>
#include <stdexcept>

#include "core/error.h"

namespace aida::preprocess {
namespace {

constexpr double kJoinTolerance_m = 0.01;
constexpr std::size_t kMaxLanes = 10000;

bool Joins(const interaction::Lanelet& a, const interaction::Lanelet& b) {
  if (a.left_last_node == b.left_first_node && a.right_last_node == b.right_first_node) return true;
  return (a.left_m.back() - b.left_m.front()).norm() < kJoinTolerance_m &&
         (a.right_m.back() - b.right_m.front()).norm() < kJoinTolerance_m;
}

}  // namespace

LaneNetwork::LaneNetwork(interaction::LaneletMap map) : map_(std::move(map)) {
  const int n = static_cast<int>(map_.lanelets.size());
  if (n == 0) throw InputError({map_.source, 0, "relation"}, "the map has no lanelets (relations tagged type=lanelet)");
  successors_.assign(n, {});
  std::vector<int> num_predecessors(n, 0);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      if (a != b && Joins(map_.lanelets[a], map_.lanelets[b])) {
        successors_[a].push_back(b);
        ++num_predecessors[b];
      }
    }
  }
  // Maximal paths by depth-first search from every lanelet without predecessor; lanelets only reachable
  // through cycles start paths of their own. A lanelet is never repeated within a path.
  std::vector<char> covered(n, 0);
  std::vector<int> path;
  std::vector<char> on_path(n, 0);
  std::function<void(int)> extend = [&](int lanelet) {
    path.push_back(lanelet);
    on_path[lanelet] = 1;
    covered[lanelet] = 1;
    bool extended = false;
    for (int next : successors_[lanelet]) {
      if (on_path[next]) continue;
      extended = true;
      extend(next);
    }
    if (!extended) {
      if (lanes_.size() >= kMaxLanes) {
        throw InputError({map_.source, 0, ""}, "more than 10000 lanes (successor paths) in the map");
      }
      std::vector<geometry::Point> centre;
      std::string id;
      for (std::size_t i = 0; i < path.size(); ++i) {
        const auto& c = map_.lanelets[path[i]].centreline_m;
        centre.insert(centre.end(), c.begin() + (i == 0 ? 0 : 1), c.end());
        id += (i ? "-" : "") + std::to_string(map_.lanelets[path[i]].id);
      }
      try {
        lanes_.push_back(Lane{id, path, geometry::FrenetPath(centre)});
      } catch (const std::invalid_argument& e) {
        throw InputError({map_.source, 0, "lanelet"}, "lane of lanelets " + id + ": " + e.what());
      }
    }
    on_path[lanelet] = 0;
    path.pop_back();
  };
  for (int l = 0; l < n; ++l) {
    if (num_predecessors[l] == 0) extend(l);
  }
  for (int l = 0; l < n; ++l) {
    if (!covered[l]) extend(l);
  }
  lanes_of_lanelet_.assign(n, {});
  lane_membership_.assign(lanes_.size(), std::vector<char>(n, 0));
  for (int lane = 0; lane < static_cast<int>(lanes_.size()); ++lane) {
    for (int l : lanes_[lane].lanelets) {
      lanes_of_lanelet_[l].push_back(lane);
      lane_membership_[lane][l] = 1;
    }
  }
}

bool LaneNetwork::IsSuccessor(int from, int to) const {
  const auto& s = successors_[from];
  return std::find(s.begin(), s.end(), to) != s.end();
}

bool LaneNetwork::LaneContains(int lane, int lanelet) const { return lane_membership_[lane][lanelet] != 0; }

LaneletMatch LaneNetwork::MatchBox(const std::array<geometry::Point, 4>& box, std::vector<geometry::Point>& scratch_a,
                                   std::vector<geometry::Point>& scratch_b) const {
  geometry::Aabb bounds;
  for (const auto& p : box) bounds.Extend(p);
  LaneletMatch best;
  for (int l = 0; l < static_cast<int>(map_.lanelets.size()); ++l) {
    const auto& lanelet = map_.lanelets[l];
    if (!lanelet.box.Overlaps(bounds)) continue;
    const double area = geometry::ConvexOverlapArea(box.data(), 4, lanelet.polygon_m, scratch_a, scratch_b);
    if (area > best.overlap_m2) {
      best.lanelet = l;
      best.overlap_m2 = area;
    }
  }
  return best;
}

}  // namespace aida::preprocess
