// Synthetic INTERACTION recordings for tests: a straight multi-lane road along +x written as a lanelet2
// map, and vehicles driving scripted longitudinal profiles on it.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "interaction/interaction_writer.h"

namespace aida::testing {

// A fresh directory under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "aida_test_XXXXXX").string();
    path_ = ::mkdtemp(pattern.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline constexpr double kLaneWidth_m = 3.5;

// Lane i (0 = rightmost) of a straight road along +x from x = 0 to length_m, split into
// `lanelets_per_lane` lanelets of equal length. Lanelet ids: 1000 * (i + 1) + k. Lane centre y = (i + 0.5) w.
inline void WriteStraightRoad(const std::filesystem::path& path, int num_lanes, double length_m,
                              int lanelets_per_lane = 1) {
  std::vector<interaction::OsmWay> ways;
  std::vector<interaction::OsmLanelet> lanelets;
  const double piece = length_m / lanelets_per_lane;
  for (int k = 0; k < lanelets_per_lane; ++k) {
    for (int b = 0; b <= num_lanes; ++b) {
      interaction::OsmWay way;
      way.id = 100000 + 100 * k + b;
      for (int p = 0; p <= 10; ++p) way.points_m.emplace_back(k * piece + piece * p / 10.0, b * kLaneWidth_m);
      way.type = (b == 0 || b == num_lanes) ? "road_border" : "line_thin";
      way.subtype = (b == 0 || b == num_lanes) ? "" : "dashed";
      ways.push_back(way);
    }
    for (int i = 0; i < num_lanes; ++i) {
      lanelets.push_back({1000L * (i + 1) + k, 100000L + 100 * k + i + 1, 100000L + 100 * k + i, "road"});
    }
  }
  interaction::WriteLaneletOsm(path, ways, lanelets);
}

// A road turning left along a circular arc: it starts at the origin heading +x, its right border has
// radius `radius_m` about the centre (0, radius_m) and length `length_m`. Bound b (0 = right border) lies
// b * kLaneWidth_m left of the right border; every bound of a lanelet has a vertex at the same angles (one
// per <= 2 m of the right border, a chord error below 2 mm at 300 m), so lanelet centrelines are exact arcs
// of radius radius_m - (i + 0.5) w through those vertices. Lanelet and way ids as in WriteStraightRoad.
inline void WriteArcRoad(const std::filesystem::path& path, int num_lanes, double radius_m, double length_m,
                         int lanelets_per_lane = 1) {
  std::vector<interaction::OsmWay> ways;
  std::vector<interaction::OsmLanelet> lanelets;
  const double piece_rad = length_m / radius_m / lanelets_per_lane;
  const int segments = static_cast<int>(std::ceil(length_m / lanelets_per_lane / 2.0));
  for (int k = 0; k < lanelets_per_lane; ++k) {
    for (int b = 0; b <= num_lanes; ++b) {
      interaction::OsmWay way;
      way.id = 100000 + 100 * k + b;
      const double r = radius_m - b * kLaneWidth_m;
      for (int p = 0; p <= segments; ++p) {
        const double angle = piece_rad * (k + static_cast<double>(p) / segments);
        way.points_m.emplace_back(r * std::sin(angle), radius_m - r * std::cos(angle));
      }
      way.type = (b == 0 || b == num_lanes) ? "road_border" : "line_thin";
      way.subtype = (b == 0 || b == num_lanes) ? "" : "dashed";
      ways.push_back(way);
    }
    for (int i = 0; i < num_lanes; ++i) {
      lanelets.push_back({1000L * (i + 1) + k, 100000L + 100 * k + i + 1, 100000L + 100 * k + i, "road"});
    }
  }
  interaction::WriteLaneletOsm(path, ways, lanelets);
}

// A vehicle's scripted motion on the straight road: position along x and lateral y per frame.
struct ScriptedVehicle {
  int track_id = 1;
  int first_frame = 1;
  int num_frames = 100;
  double length_m = 4.0, width_m = 1.8;
  std::function<double(double t_s)> x_m;          // centre x at time t since first frame
  std::function<double(double t_s)> y_m;          // centre y
  std::string agent_type = "car";
};

// Rows with velocities by exact derivative (central difference with a tiny step) and heading along the
// velocity (or +x when standing).
inline std::vector<interaction::TrackRow> RowsOf(const std::vector<ScriptedVehicle>& vehicles) {
  std::vector<interaction::TrackRow> rows;
  for (const ScriptedVehicle& v : vehicles) {
    for (int f = 0; f < v.num_frames; ++f) {
      const double t = 0.1 * f, h = 1e-5;
      interaction::TrackRow r;
      r.track_id = v.track_id;
      r.frame_id = v.first_frame + f;
      r.timestamp_ms = 100LL * r.frame_id;
      r.agent_type = v.agent_type;
      r.x_m = v.x_m(t);
      r.y_m = v.y_m(t);
      r.vx_mps = (v.x_m(t + h) - v.x_m(t - h)) / (2 * h);
      r.vy_mps = (v.y_m(t + h) - v.y_m(t - h)) / (2 * h);
      r.psi_rad = std::hypot(r.vx_mps, r.vy_mps) > 1e-6 ? std::atan2(r.vy_mps, r.vx_mps) : 0.0;
      r.length_m = v.length_m;
      r.width_m = v.width_m;
      rows.push_back(r);
    }
  }
  return rows;
}

inline std::function<double(double)> Constant(double value) {
  return [value](double) { return value; };
}
inline std::function<double(double)> Linear(double x0, double speed) {
  return [x0, speed](double t) { return x0 + speed * t; };
}
inline double LaneCentreY(int lane) { return (lane + 0.5) * kLaneWidth_m; }

// Path of a data file shipped in tests/data.
inline std::filesystem::path TestData(const std::string& relative) {
  const char* root = std::getenv("AIDA_SOURCE_DIR");
  return std::filesystem::path(root ? root : ".") / "tests" / "data" / relative;
}

// Followers behind leads whose speed oscillates, one pair per lane and 300 m apart: a small dataset with
// enough car-following episodes for every training command.
inline void WriteFollowingScene(const std::filesystem::path& dir) {
  WriteStraightRoad(dir / "road.osm", 2, 2500.0, 5);
  std::vector<ScriptedVehicle> vehicles;
  int id = 1;
  for (int pair = 0; pair < 6; ++pair) {
    const double x0 = 20.0 + 300.0 * (pair / 2), speed = 8.0 + pair, amplitude = 0.5 + 0.2 * pair;
    const double y = LaneCentreY(pair % 2), gap = 12.0 + 2.0 * pair, lag = 1.0 + 0.1 * pair;
    // Lead: x(t) = x0 + gap + v t + (A / w) sin(w t); follower: the lead's path delayed by `lag`.
    const auto lead_x = [=](double t) { return x0 + gap + speed * t + amplitude / 0.3 * std::sin(0.3 * t); };
    vehicles.push_back({id++, 1, 400, 4.0, 1.8, lead_x, Constant(y)});
    vehicles.push_back({id++, 1, 400, 4.0, 1.8, [=](double t) { return lead_x(t - lag) - gap; }, Constant(y)});
  }
  std::ofstream(dir / "vehicle_tracks_000.csv") << interaction::FormatTrackCsv(RowsOf(vehicles), 6);
}

}  // namespace aida::testing
