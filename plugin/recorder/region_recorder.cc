#include "recorder/region_recorder.h"

#include <cmath>

#include "core/finite_difference.h"

namespace aida::recorder {

RegionRecorder::RegionRecorder(RegionBox box, TrackingNoise noise, std::uint64_t seed)
    : box_(box), noise_(noise), rho_(noise.correlation_s > 0 ? std::exp(-0.1 / noise.correlation_s) : 0.0), rng_(seed) {}

void RegionRecorder::BeginRecording() {
  frame_ = 0;
  open_track_.clear();
  tracks_.clear();
  rows_.clear();
  noise_state_m_.clear();
}

void RegionRecorder::AddFrame(const std::vector<sumo::VehicleSnapshot>& vehicles) {
  ++frame_;
  std::map<std::string, int> still_inside;
  for (const sumo::VehicleSnapshot& v : vehicles) {
    const geometry::Point centre = v.centre_m();
    if (!box_.Contains(centre)) continue;
    int index;
    const auto it = open_track_.find(v.id);
    if (it != open_track_.end()) {
      index = it->second;
    } else {
      index = static_cast<int>(tracks_.size());
      tracks_.push_back({index + 1, v.id, v.type_id, frame_, frame_});
      rows_.emplace_back();
      noise_state_m_.push_back({noise_.sd_m * normal_(rng_), noise_.sd_m * normal_(rng_)});  // stationary start
    }
    still_inside[v.id] = index;
    tracks_[index].last_frame = frame_;
    const double yaw = v.yaw_rad();
    interaction::TrackRow row;
    row.track_id = index + 1;
    row.frame_id = frame_;
    row.timestamp_ms = 100LL * frame_;
    const auto type = agent_types_.find(v.type_id);
    row.agent_type = type == agent_types_.end() ? "car" : type->second;
    row.x_m = centre.x();
    row.y_m = centre.y();
    if (noise_.sd_m > 0) {
      auto& n = noise_state_m_[index];
      if (rows_[index].size() > 0) {
        const double innovation_m = noise_.sd_m * std::sqrt(1.0 - rho_ * rho_);
        for (double& axis : n) axis = rho_ * axis + innovation_m * normal_(rng_);
      }
      row.x_m += n[0];
      row.y_m += n[1];
    }
    row.vx_mps = v.speed_mps * std::cos(yaw);
    row.vy_mps = v.speed_mps * std::sin(yaw);
    row.psi_rad = std::remainder(yaw, 2 * M_PI);
    row.length_m = v.length_m;
    row.width_m = v.width_m;
    rows_[index].push_back(row);
  }
  open_track_ = std::move(still_inside);  // vehicles not seen this frame will get a new id if they return
}

std::vector<interaction::TrackRow> RegionRecorder::Rows() const {
  std::vector<interaction::TrackRow> all;
  std::vector<double> x, y, vx, vy;
  for (const auto& track : rows_) {
    const std::size_t first = all.size();
    all.insert(all.end(), track.begin(), track.end());
    if (noise_.sd_m <= 0 || track.size() < 2) continue;
    // A tracker's velocities: differences of the noisy positions.
    x.clear();
    y.clear();
    for (const interaction::TrackRow& r : track) {
      x.push_back(r.x_m);
      y.push_back(r.y_m);
    }
    CentralDifference(x, 0.1, vx);
    CentralDifference(y, 0.1, vy);
    for (std::size_t i = 0; i < track.size(); ++i) {
      all[first + i].vx_mps = vx[i];
      all[first + i].vy_mps = vy[i];
    }
  }
  return all;
}

}  // namespace aida::recorder
