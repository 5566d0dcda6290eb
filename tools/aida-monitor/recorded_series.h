// One vehicle's steps from a monitor recording (`aida-monitor record`): steps.csv and models.json read
// into the heat maps' series. Every malformed value is an InputError naming the file, line and field.
#pragma once

#include <filesystem>
#include <string>

#include "common/belief_heat_maps.h"

namespace aida::monitor {

struct RecordedSeries {
  tools::BeliefSeries series;
  std::vector<double> action_means_mps2;  // of the vehicle's model, from models.json; empty when not listed
};

// The samples of `vehicle` in <record>/steps.csv, in file order, and its model's action means from
// <record>/models.json. InputError when the vehicle has no samples.
RecordedSeries ReadRecordedSeries(const std::filesystem::path& record, const std::string& vehicle);

}  // namespace aida::monitor
