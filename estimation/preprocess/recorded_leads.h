// A recording's own lead annotation as a cross-check of our lead detection (NGSIM's Preceding column, written
// by `aida convert ngsim`). The file sits beside its track file: leads_vehicle_tracks_NNN.csv (not matched by
// the vehicle_tracks_*.csv of a track directory) with the header track_id,frame_id,lead_track_id (0: the
// annotation has no lead at that frame).
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "preprocess/dataset.h"

namespace aida::preprocess {

struct RecordedLeads {
  std::map<std::pair<int, int>, int> lead_of;  // (track_id, frame_id) -> lead track id, 0 for none
};

// The sidecar path of a track file: <dir>/leads_<stem>.csv.
std::filesystem::path RecordedLeadsPath(const std::filesystem::path& track_file);

// Reads the sidecar; InputError naming file, line and field for a malformed one.
RecordedLeads ReadRecordedLeads(const std::filesystem::path& path);

// Over every step of the episodes whose recording has an annotation (`by_recording`, keyed like
// Episode::recording): the frames where the annotation names our lead, names another vehicle, or names none;
// frame = timestamp_ms / 100. Null when no episode has an annotation.
nlohmann::json LeadAgreement(const Dataset& dataset, const std::map<std::string, RecordedLeads>& by_recording);

}  // namespace aida::preprocess
