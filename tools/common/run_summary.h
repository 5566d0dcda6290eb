// What the tables of `aida-sumo study` and `aida sweep` read from one `aida-sumo run`'s summary.json.
#pragma once

#include <filesystem>
#include <map>
#include <string>

namespace aida::cli {

// Envelope interventions among some agent-steps.
struct InterventionTally {
  long agent_steps = 0, interventions = 0;
  double rate() const { return agent_steps > 0 ? static_cast<double>(interventions) / static_cast<double>(agent_steps) : 0.0; }
  InterventionTally& operator+=(const InterventionTally& o) {
    agent_steps += o.agent_steps;
    interventions += o.interventions;
    return *this;
  }
};

// Counts, rates and headways of one run; NaN where the summary has no such value (e.g. no controlled
// headways in a run without model cars).
struct RunSummary {
  double contacts = 0, primary = 0, secondary = 0, cut_in = 0, sumo = 0, per_mvkm = 0, per_mvkm_primary = 0, intervention_rate = 0,
         throughput = 0, speed = 0, headway_p10 = 0, headway_p50 = 0, headway_p90 = 0, sumo_headway_p50 = 0, bounded = 0;
  double free_road_share = 0;  // of the agent-steps, driven by the free-road law
  // The envelope's condition against the drivers' own next speeds (1 Hz sample): the share of model-driven
  // and of SUMO drivers' steps it would have replaced (NaN without such steps).
  double above_envelope_model = 0, above_envelope_sumo = 0;
  // The model cars' car-following steps outside their training support (sumo::SupportTally); NaN when no
  // model file records its support or there were no such steps.
  double outside_support_share = 0;
  // Envelope interventions by the model cars' vType, all models pooled. Empty for summaries written before
  // the tally.
  std::map<std::string, InterventionTally> envelope_by_vtype;
  std::string free_road;       // who drove with no leader: "law" or "model"
  std::string outside_support_driver = "model";  // who drove outside the training support (summaries before it: "model")
  std::string code_version;    // of the aida-sumo that ran it
};

// InputError naming the file when it is not a summary of this aida-sumo (one of an older version, say):
// the contacts, the envelope's counts, the collisions and the throughput must be there.
RunSummary ReadRunSummary(const std::filesystem::path& summary_path);

}  // namespace aida::cli
