#include "subscriber.h"

#include <dds/dds.h>

#include <mutex>

#include "aida_topics.h"
#include "core/error.h"
#include "dds/dds_publisher.h"

namespace aida::monitor {
namespace {

std::mutex g_qos_mutex;
std::vector<std::string> g_incompatible;  // listener callbacks run on DDS threads

const char* PolicyName(dds_qos_policy_id_t id) {
  switch (id) {
    case DDS_RELIABILITY_QOS_POLICY_ID: return "RELIABILITY";
    case DDS_DURABILITY_QOS_POLICY_ID: return "DURABILITY";
    case DDS_HISTORY_QOS_POLICY_ID: return "HISTORY";
    case DDS_DEADLINE_QOS_POLICY_ID: return "DEADLINE";
    case DDS_OWNERSHIP_QOS_POLICY_ID: return "OWNERSHIP";
    case DDS_LIVELINESS_QOS_POLICY_ID: return "LIVELINESS";
    default: return "other policy";
  }
}

void OnIncompatibleQos(dds_entity_t reader, const dds_requested_incompatible_qos_status_t status, void*) {
  char name[128] = "";
  dds_get_name(dds_get_topic(reader), name, sizeof name);
  std::lock_guard<std::mutex> lock(g_qos_mutex);
  g_incompatible.push_back(std::string("incompatible QoS on topic ") + name + ": the writer cannot offer the requested " +
                           PolicyName(static_cast<dds_qos_policy_id_t>(status.last_policy_id)));
}

int Check(int rc, const char* what) {
  if (rc < 0) throw InputError({"dds", 0, what}, std::string("Cyclone DDS: ") + dds_strretcode(rc));
  return rc;
}

int Reader(int participant, const dds_topic_descriptor_t* type, const char* name, dds_qos_t* qos) {
  const int topic = Check(dds_create_topic(participant, type, name, nullptr, nullptr), name);
  dds_listener_t* listener = dds_create_listener(nullptr);
  dds_lset_requested_incompatible_qos(listener, OnIncompatibleQos);
  const int reader = Check(dds_create_reader(participant, topic, qos, listener), name);
  dds_delete_listener(listener);
  dds_delete_qos(qos);
  return reader;
}

// The step reader keeps up to 64 samples per vehicle (the writer keeps 1), so a monitor that falls briefly
// behind loses nothing; `reliable` requests what the writer cannot offer (reported as incompatible QoS).
dds_qos_t* StepReaderQos(bool reliable) {
  dds_qos_t* q = dds::TopicQos(dds::TopicKind::kStep);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 64);
  if (reliable) dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  return q;
}

const char* EventName(aida_dds_EventKind k) {
  switch (k) {
    case aida_dds_RUN_START: return "run_start";
    case aida_dds_RUN_END: return "run_end";
    case aida_dds_ATTACH: return "attach";
    case aida_dds_DETACH: return "detach";
    case aida_dds_COLLISION: return "collision";
    case aida_dds_INTERVENTION: return "intervention";
  }
  return "unknown";
}

// Takes every available sample of `reader` (loaned), calling `handle` on each valid one.
template <typename T, typename F>
int TakeAll(int reader, F&& handle) {
  constexpr int kMax = 256;
  void* samples[kMax] = {nullptr};
  dds_sample_info_t infos[kMax];
  int total = 0;
  while (true) {
    samples[0] = nullptr;
    const int n = dds_take(reader, samples, infos, kMax, kMax);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      if (infos[i].valid_data) handle(*static_cast<const T*>(samples[i]));
    }
    dds_return_loan(reader, samples, n);
    total += n;
    if (n < kMax) break;
  }
  return total;
}

}  // namespace

Subscriber::Subscriber(int domain, bool reliable_steps) {
  dds::UseLoopbackConfigUnlessSet();
  participant_ = Check(dds_create_participant(domain, nullptr, nullptr), "participant");
  step_reader_ = Reader(participant_, &aida_dds_AgentStep_desc, dds::kStepTopic, StepReaderQos(reliable_steps));
  model_reader_ = Reader(participant_, &aida_dds_ModelInfo_desc, dds::kModelTopic, dds::TopicQos(dds::TopicKind::kMetadata));
  run_reader_ = Reader(participant_, &aida_dds_RunInfo_desc, dds::kRunTopic, dds::TopicQos(dds::TopicKind::kMetadata));
  event_reader_ = Reader(participant_, &aida_dds_Event_desc, dds::kEventTopic, dds::TopicQos(dds::TopicKind::kEvent));
  waitset_ = Check(dds_create_waitset(participant_), "waitset");
  for (int reader : {step_reader_, model_reader_, run_reader_, event_reader_}) {
    const int condition = Check(dds_create_readcondition(reader, DDS_ANY_STATE), "read condition");
    Check(dds_waitset_attach(waitset_, condition, reader), "waitset");
  }
}

Subscriber::~Subscriber() { dds_delete(participant_); }

std::vector<std::string> Subscriber::incompatible_qos() const {
  std::lock_guard<std::mutex> lock(g_qos_mutex);
  return g_incompatible;
}

int Subscriber::Poll(int timeout_ms) {
  dds_waitset_wait(waitset_, nullptr, 0, DDS_MSECS(timeout_ms));
  int n = TakeAll<aida_dds_ModelInfo>(model_reader_, [&](const aida_dds_ModelInfo& m) {
    ModelInfo info;
    info.model_id = m.model_id;
    info.model_file = m.model_file;
    info.model_type = m.model_type;
    info.num_states = m.num_states;
    info.num_actions = m.num_actions;
    info.action_means_mps2.assign(m.action_means_mps2._buffer, m.action_means_mps2._buffer + m.action_means_mps2._length);
    for (std::uint32_t k = 0; k < m.feature_names._length; ++k) info.feature_names.emplace_back(m.feature_names._buffer[k]);
    if (on_model) on_model(info);
  });
  n += TakeAll<aida_dds_RunInfo>(run_reader_, [&](const aida_dds_RunInfo& r) {
    if (on_run) on_run({r.run_id, r.scenario, r.code_version, r.seed, r.step_s, r.running});
  });
  n += TakeAll<aida_dds_AgentStep>(step_reader_, [&](const aida_dds_AgentStep& s) {
    step_.vehicle = s.vehicle;  // reuses the string's capacity
    VehicleStats& stats = vehicles_[step_.vehicle];
    loss_.Observe(stats, static_cast<std::int64_t>(s.sequence_number), static_cast<std::int64_t>(s.sim_time_ms));
    if (!on_step) return;
    StepSample& out = step_;
    out.sim_time_ms = s.sim_time_ms;
    out.sequence_number = s.sequence_number;
    out.model_id = s.model_id;
    out.gap_m = s.gap_m;
    out.rel_speed_mps = s.rel_speed_mps;
    out.tau_inv_per_s = s.tau_inv_per_s;
    out.speed_mps = s.speed_mps;
    out.belief.assign(s.belief._buffer, s.belief._buffer + s.belief._length);
    out.action_probabilities.assign(s.action_probabilities._buffer, s.action_probabilities._buffer + s.action_probabilities._length);
    out.action = s.action;
    out.commanded_accel_mps2 = s.commanded_accel_mps2;
    out.realised_accel_mps2 = s.realised_accel_mps2;
    out.free_road_law = s.free_road_law;
    out.envelope_intervened = s.envelope_intervened;
    on_step(out);
  });
  n += TakeAll<aida_dds_Event>(event_reader_, [&](const aida_dds_Event& e) {
    if (on_event) on_event({e.vehicle, EventName(e.kind), e.other, e.detail, e.sim_time_ms});
  });
  return n;
}

}  // namespace aida::monitor
