#include "preprocess/recorded_leads.h"

#include <cmath>

#include "core/csv_table.h"
#include "core/error.h"

namespace aida::preprocess {

std::filesystem::path RecordedLeadsPath(const std::filesystem::path& track_file) {
  return track_file.parent_path() / ("leads_" + track_file.stem().string() + ".csv");
}

RecordedLeads ReadRecordedLeads(const std::filesystem::path& path) {
  const CsvTable t = CsvTable::Read(path);
  const std::size_t ct = t.Column("track_id"), cf = t.Column("frame_id"), cl = t.Column("lead_track_id");
  RecordedLeads leads;
  for (std::size_t i = 0; i < t.num_rows(); ++i) {
    const double track = t.Number(i, ct), frame = t.Number(i, cf), lead = t.Number(i, cl);
    if (track != std::floor(track) || frame != std::floor(frame) || lead != std::floor(lead) || lead < 0) {
      throw InputError({path.string(), static_cast<long>(i + 2), "row"}, "track, frame and lead ids must be integers, lead >= 0");
    }
    leads.lead_of[{static_cast<int>(track), static_cast<int>(frame)}] = static_cast<int>(lead);
  }
  return leads;
}

nlohmann::json LeadAgreement(const Dataset& dataset, const std::map<std::string, RecordedLeads>& by_recording) {
  long same = 0, other = 0, none = 0, unannotated = 0;
  for (const Episode& e : dataset.episodes) {
    const auto it = by_recording.find(e.recording);
    if (it == by_recording.end()) continue;
    for (int t = 0; t < e.num_steps(); ++t) {
      const int frame = static_cast<int>(std::lround(e.steps(t, kTimeMs) / 100.0));
      const auto lead = it->second.lead_of.find({e.track_id, frame});
      if (lead == it->second.lead_of.end()) {
        ++unannotated;
      } else if (lead->second == e.lead_track_id) {
        ++same;
      } else {
        ++(lead->second == 0 ? none : other);
      }
    }
  }
  const long compared = same + other + none;
  if (compared + unannotated == 0) return nullptr;
  return {{"frames_compared", compared},
          {"same_lead", same},
          {"other_lead", other},
          {"no_recorded_lead", none},
          {"frames_not_annotated", unannotated},
          {"agreement", compared > 0 ? static_cast<double>(same) / static_cast<double>(compared) : 0.0}};
}

}  // namespace aida::preprocess
