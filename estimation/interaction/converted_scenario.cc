#include "interaction/converted_scenario.h"

#include <algorithm>
#include <cmath>

namespace aida::interaction {

void AddStraightLanelet(ConvertedScenario& s, const std::string& lane, long lanelet_id, double x_from_m, double x_to_m, double left_y_m,
                        double right_y_m, bool left_is_border, bool right_is_border) {
  const long way_id = static_cast<long>(s.ways.size()) + 1;
  OsmWay left{way_id, {{x_from_m, left_y_m}, {x_to_m, left_y_m}}}, right{way_id + 1, {{x_from_m, right_y_m}, {x_to_m, right_y_m}}};
  if (left_is_border) left.type = "road_border", left.subtype = "";
  if (right_is_border) right.type = "road_border", right.subtype = "";
  s.ways.push_back(left);
  s.ways.push_back(right);
  s.lanelets.push_back({lanelet_id, left.id, right.id});
  s.lanelet_ids.insert(lanelet_id);
  if (!s.lanes.is_object()) s.lanes = nlohmann::json::object();
  s.lanes[lane] = {{"lanelet", lanelet_id},
                   {"centre_y_m", 0.5 * (left_y_m + right_y_m)},
                   {"width_m", std::abs(left_y_m - right_y_m)},
                   {"x_range_m", {std::min(x_from_m, x_to_m), std::max(x_from_m, x_to_m)}}};
}

double ConvertedHeading(double vx_mps, double vy_mps, double road_rad, double max_deviation_rad) {
  constexpr double kStoppedSpeed_mps = 1.0;
  if (std::hypot(vx_mps, vy_mps) < kStoppedSpeed_mps) return road_rad;
  const double deviation = std::remainder(std::atan2(vy_mps, vx_mps) - road_rad, 2.0 * M_PI);
  return std::remainder(road_rad + std::clamp(deviation, -max_deviation_rad, max_deviation_rad), 2.0 * M_PI);
}

}  // namespace aida::interaction
