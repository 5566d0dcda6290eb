#include "dds/dds_publisher.h"

#include <dds/dds.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "aida_topics.h"
#include "core/error.h"

namespace aida::dds {
namespace {

// DDS return codes to our error type, naming what failed.
int Check(int rc, const char* what) {
  if (rc < 0) throw InputError({"dds", 0, what}, std::string("Cyclone DDS: ") + dds_strretcode(rc) + " (CYCLONEDDS_URI=" +
                                                     (std::getenv("CYCLONEDDS_URI") ? std::getenv("CYCLONEDDS_URI") : "") + ")");
  return rc;
}

void CopyBounded(char* out, std::size_t capacity, const std::string& text) {
  const std::size_t n = std::min(capacity - 1, text.size());
  std::memcpy(out, text.data(), n);
  out[n] = '\0';
}

std::int64_t Milliseconds(double time_s) { return std::llround(time_s * 1000.0); }

int Writer(int participant, const dds_topic_descriptor_t* type, const char* name, dds_qos_t* qos) {
  const int topic = Check(dds_create_topic(participant, type, name, qos, nullptr), name);
  const int writer = Check(dds_create_writer(participant, topic, qos, nullptr), name);
  dds_delete_qos(qos);
  return writer;
}

}  // namespace

dds_qos_t* TopicQos(TopicKind kind) {
  dds_qos_t* q = dds_create_qos();
  const bool step = kind == TopicKind::kStep;
  dds_qset_reliability(q, step ? DDS_RELIABILITY_BEST_EFFORT : DDS_RELIABILITY_RELIABLE, step ? 0 : DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, kind == TopicKind::kEvent ? 64 : 1);
  dds_qset_durability(q, kind == TopicKind::kMetadata ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  return q;
}

std::string LoopbackConfigPath() { return AIDA_DDS_CONFIG; }

std::string UseLoopbackConfigUnlessSet() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr || *uri == '\0') ::setenv("CYCLONEDDS_URI", ("file://" + LoopbackConfigPath()).c_str(), 1);
  return std::getenv("CYCLONEDDS_URI");
}

StepPublisher::StepPublisher(PublisherOptions options) : options_(std::move(options)) {
  UseLoopbackConfigUnlessSet();
  participant_ = Check(dds_create_participant(options_.domain, nullptr, nullptr), "participant");
  dds_write_set_batch(true);  // applies to the domains that exist, so after the participant; see Flush()
  step_writer_ = Writer(participant_, &aida_dds_AgentStep_desc, kStepTopic, TopicQos(TopicKind::kStep));
  model_writer_ = Writer(participant_, &aida_dds_ModelInfo_desc, kModelTopic, TopicQos(TopicKind::kMetadata));
  run_writer_ = Writer(participant_, &aida_dds_RunInfo_desc, kRunTopic, TopicQos(TopicKind::kMetadata));
  event_writer_ = Writer(participant_, &aida_dds_Event_desc, kEventTopic, TopicQos(TopicKind::kEvent));
  PublishRun(true);
  PublishEvent(EventKind::kRunStart, "", 0.0, "", options_.scenario);
  Flush();
}

bool StepPublisher::WaitForSubscriber(double timeout_s) {
  const auto deadline = dds_time() + static_cast<dds_duration_t>(timeout_s * 1e9);
  while (true) {
    dds_publication_matched_status_t status{};
    dds_get_publication_matched_status(step_writer_, &status);
    if (status.current_count > 0) return true;
    if (dds_time() >= deadline) return false;
    dds_sleepfor(DDS_MSECS(20));
  }
}

void StepPublisher::Flush() {
  for (int writer : {step_writer_, event_writer_, model_writer_, run_writer_}) dds_write_flush(writer);
}

StepPublisher::~StepPublisher() {
  try {
    PublishEvent(EventKind::kRunEnd, "", 0.0, "", options_.scenario);
    PublishRun(false);
    Flush();
    dds_wait_for_acks(event_writer_, DDS_SECS(1));
    dds_wait_for_acks(run_writer_, DDS_SECS(1));
  } catch (...) {
    // Never throw from a destructor; the participant goes away below.
  }
  dds_delete(participant_);
}

void StepPublisher::PublishRun(bool running) {
  aida_dds_RunInfo run{};
  CopyBounded(run.run_id, sizeof run.run_id, options_.run_id);
  run.scenario = const_cast<char*>(options_.scenario.c_str());
  run.seed = options_.seed;
  run.code_version = const_cast<char*>(AIDA_CODE_VERSION);
  run.step_s = options_.step_s;
  run.running = running;
  Check(dds_write(run_writer_, &run), kRunTopic);
}

std::uint32_t StepPublisher::AddModel(const std::string& file, const model_io::ModelFile& model) {
  const auto id = static_cast<std::uint32_t>(action_means_.size());
  const Eigen::VectorXd& means = model.discretisation.mixture.means;
  action_means_.emplace_back(means.data(), means.data() + means.size());
  std::vector<float> means_f(means.data(), means.data() + means.size());
  aida_dds_ModelInfo info{};
  info.model_id = id;
  info.model_file = const_cast<char*>(file.c_str());
  info.model_type = const_cast<char*>(model.model_type.c_str());
  info.num_states = model.model_type == "aida"
                        ? static_cast<std::uint32_t>(model_io::AidaLayoutOf(model.hyperparameters, static_cast<int>(means.size()), file).num_states)
                        : 0;
  info.num_actions = model.model_type == "idm" ? 0 : static_cast<std::uint32_t>(means.size());
  info.action_means_mps2._buffer = means_f.data();
  info.action_means_mps2._length = info.action_means_mps2._maximum = static_cast<std::uint32_t>(means_f.size());
  char names[4][33];
  const char* features[] = {"gap_m", "rel_speed_mps", "tau_inv_per_s", "speed_mps"};
  for (int k = 0; k < 4; ++k) CopyBounded(names[k], sizeof names[k], features[k]);
  info.feature_names._buffer = names;
  info.feature_names._length = info.feature_names._maximum = 4;
  Check(dds_write(model_writer_, &info), kModelTopic);
  dds_write_flush(model_writer_);  // a model is announced at once, before its first steps
  return id;
}

void StepPublisher::PublishStep(const std::string& vehicle, std::uint32_t model_id, double time_s, const features::CarFollowingObservation& o,
                                const models::DriverAgent& agent, double accel_mps2, double commanded_accel_mps2, double realised_accel_mps2) {
  aida_dds_AgentStep s{};
  CopyBounded(s.vehicle, sizeof s.vehicle, vehicle);
  s.sim_time_ms = Milliseconds(time_s);
  s.sequence_number = sequence_[vehicle]++;
  s.model_id = model_id;
  s.gap_m = static_cast<float>(o.gap_m);
  s.rel_speed_mps = static_cast<float>(o.rel_speed_mps);
  s.tau_inv_per_s = static_cast<float>(o.tau_inv_per_s);
  s.speed_mps = static_cast<float>(o.speed_mps);
  const Eigen::VectorXd& belief = agent.Belief();
  const Eigen::VectorXd& pi = agent.ActionProbabilities();
  belief_.assign(belief.data(), belief.data() + std::min<Eigen::Index>(belief.size(), 256));
  probabilities_.assign(pi.data(), pi.data() + std::min<Eigen::Index>(pi.size(), 64));
  s.belief._buffer = belief_.data();
  s.belief._length = s.belief._maximum = static_cast<std::uint32_t>(belief_.size());
  s.action_probabilities._buffer = probabilities_.data();
  s.action_probabilities._length = s.action_probabilities._maximum = static_cast<std::uint32_t>(probabilities_.size());
  s.action = -1;
  if (!probabilities_.empty() && model_id < action_means_.size()) {
    const auto& means = action_means_[model_id];
    const auto it = std::find(means.begin(), means.end(), accel_mps2);
    if (it != means.end()) s.action = static_cast<std::int16_t>(it - means.begin());
  }
  s.commanded_accel_mps2 = static_cast<float>(commanded_accel_mps2);
  s.realised_accel_mps2 = static_cast<float>(realised_accel_mps2);
  Check(dds_write(step_writer_, &s), kStepTopic);
  ++samples_;
  payload_bytes_ += static_cast<long>(vehicle.size() + 8 + 8 + 4 + 16 + 4 * (belief_.size() + probabilities_.size()) + 8 + 2 + 8);
}

void StepPublisher::PublishEvent(EventKind kind, const std::string& vehicle, double time_s, const std::string& other,
                                 const std::string& detail) {
  aida_dds_Event e{};
  CopyBounded(e.vehicle, sizeof e.vehicle, vehicle);
  e.sim_time_ms = Milliseconds(time_s);
  e.kind = static_cast<aida_dds_EventKind>(static_cast<int>(kind));
  CopyBounded(e.other, sizeof e.other, other);
  e.detail = const_cast<char*>(detail.c_str());
  Check(dds_write(event_writer_, &e), kEventTopic);
}

}  // namespace aida::dds
