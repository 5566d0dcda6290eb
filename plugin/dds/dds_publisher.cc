#include "dds/dds_publisher.h"

#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "aida_topics.h"
#include "core/error.h"
#include "core/code_version.h"

namespace aida::dds {
namespace {

// Adds the wall time of its scope to a simulation-thread total.
class ScopeTimer {
 public:
  explicit ScopeTimer(double& total_s) : total_s_(total_s), start_(std::chrono::steady_clock::now()) {}
  ~ScopeTimer() { total_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  ScopeTimer(const ScopeTimer&) = delete;
  ScopeTimer& operator=(const ScopeTimer&) = delete;

 private:
  double& total_s_;
  std::chrono::steady_clock::time_point start_;
};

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
  writer_ = std::thread([this] { WriterLoop(); });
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
  const ScopeTimer timer(simulation_thread_s_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!writer_error_.empty()) throw InputError({"dds", 0, kStepTopic}, "writing step samples failed: " + writer_error_);
    if (queued_.records.size() + filling_.records.size() > kMaxQueuedRecords) {
      // The writer thread is far behind: the queued steps are dropped (their retirements carried over).
      for (const StepRecord& r : queued_.records) {
        if (r.retire) filling_.records.push_back(r);
      }
      dropped_ += static_cast<long>(std::count_if(queued_.records.begin(), queued_.records.end(), [](const StepRecord& r) { return !r.retire; }));
      queued_.clear();
    }
    if (queued_.records.empty()) {
      std::swap(queued_, filling_);  // the usual case: the writer took the previous steps already
    } else {
      queued_.Append(filling_);
    }
  }
  wake_.notify_one();
  filling_.clear();
  for (int writer : {event_writer_, model_writer_, run_writer_}) dds_write_flush(writer);
}

void StepPublisher::StepBatch::Append(const StepBatch& other) {
  const auto offset = static_cast<std::uint32_t>(values.size());
  const std::size_t first = records.size();
  records.insert(records.end(), other.records.begin(), other.records.end());
  values.insert(values.end(), other.values.begin(), other.values.end());
  for (std::size_t i = first; i < records.size(); ++i) {
    records[i].belief_begin += offset;
    records[i].probabilities_begin += offset;
  }
  // Samples of one Flush are sent together; between Flushes the writer flushes (a vehicle may recur).
  if (!other.records.empty()) flush_points.push_back(records.size());
}

void StepPublisher::WriterLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return !queued_.records.empty() || stop_; });
    if (queued_.records.empty()) return;  // stopped, and every step handed over is written
    std::swap(queued_, writing_);
    queued_.clear();
    writing_busy_ = true;
    lock.unlock();
    std::string error;
    try {
      WriteBatch(writing_);
    } catch (const std::exception& e) {
      error = e.what();
    }
    lock.lock();
    if (!error.empty() && writer_error_.empty()) writer_error_ = error;  // reported by the next Flush
    writing_busy_ = false;
    written_.notify_all();
  }
}

void StepPublisher::WaitUntilWritten() {
  std::unique_lock<std::mutex> lock(mutex_);
  written_.wait(lock, [this] { return queued_.records.empty() && !writing_busy_; });
}

void StepPublisher::WriteBatch(StepBatch& batch) {
  long written = 0, bytes = 0;
  std::size_t next_flush = 0;
  for (std::size_t i = 0; i < batch.records.size(); ++i) {
    if (next_flush < batch.flush_points.size() && i == batch.flush_points[next_flush]) {
      dds_write_flush(step_writer_);
      ++next_flush;
    }
    const StepRecord& r = batch.records[i];
    if (r.retire) {
      const auto it = instances_.find(r.vehicle);
      if (it != instances_.end()) {
        dds_write_flush(step_writer_);  // the vehicle's last samples go out before the unregistration
        dds_unregister_instance_ih(step_writer_, it->second);
        instances_.erase(it);
      }
      continue;
    }
    aida_dds_AgentStep s{};
    std::memcpy(s.vehicle, r.vehicle, sizeof s.vehicle);
    s.sim_time_ms = r.sim_time_ms;
    s.sequence_number = r.sequence_number;
    s.model_id = r.model_id;
    s.gap_m = r.observation[0];
    s.rel_speed_mps = r.observation[1];
    s.tau_inv_per_s = r.observation[2];
    s.speed_mps = r.observation[3];
    s.belief._buffer = batch.values.data() + r.belief_begin;
    s.belief._length = s.belief._maximum = r.belief_size;
    s.action_probabilities._buffer = batch.values.data() + r.probabilities_begin;
    s.action_probabilities._length = s.action_probabilities._maximum = r.probabilities_size;
    s.action = r.action;
    s.commanded_accel_mps2 = r.commanded_accel_mps2;
    s.realised_accel_mps2 = r.realised_accel_mps2;
    s.free_road_law = r.driver.free_road_law;
    s.envelope_intervened = r.driver.envelope_intervened;
    auto [instance, first] = instances_.try_emplace(r.vehicle, 0);
    if (first) {
      // Registered once, the instance stays in the writer's table: otherwise Cyclone drops an instance
      // with no unacknowledged data after each best-effort write and rebuilds it (key hash, allocations).
      Check(dds_register_instance(step_writer_, &instance->second, &s), kStepTopic);
    }
    Check(dds_write(step_writer_, &s), kStepTopic);
    ++written;
    bytes += static_cast<long>(std::strlen(r.vehicle) + 8 + 8 + 4 + 16 + 4 * (r.belief_size + r.probabilities_size) + 8 + 2 + 8);
  }
  dds_write_flush(step_writer_);
  samples_ += written;
  payload_bytes_ += bytes;
}

StepPublisher::~StepPublisher() {
  try {
    Flush();  // the last batch
  } catch (...) {
    // Never throw from a destructor.
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  writer_.join();
  try {
    PublishEvent(EventKind::kRunEnd, "", 0.0, "", options_.scenario);
    PublishRun(false);
    Flush();
    dds_wait_for_acks(event_writer_, DDS_SECS(1));
    dds_wait_for_acks(run_writer_, DDS_SECS(1));
  } catch (...) {
    // The participant goes away below.
  }
  dds_delete(participant_);
}

void StepPublisher::PublishRun(bool running) {
  aida_dds_RunInfo run{};
  CopyBounded(run.run_id, sizeof run.run_id, options_.run_id);
  run.scenario = const_cast<char*>(options_.scenario.c_str());
  run.seed = options_.seed;
  run.code_version = const_cast<char*>(aida::CodeVersion());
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
                                const models::DriverAgent& agent, double accel_mps2, double commanded_accel_mps2, double realised_accel_mps2,
                                StepDriver driver) {
  const ScopeTimer timer(simulation_thread_s_);
  StepRecord& r = filling_.records.emplace_back();
  CopyBounded(r.vehicle, sizeof r.vehicle, vehicle);
  r.sim_time_ms = Milliseconds(time_s);
  r.sequence_number = sequence_[vehicle]++;
  r.model_id = model_id;
  r.observation[0] = static_cast<float>(o.gap_m);
  r.observation[1] = static_cast<float>(o.rel_speed_mps);
  r.observation[2] = static_cast<float>(o.tau_inv_per_s);
  r.observation[3] = static_cast<float>(o.speed_mps);
  const auto append = [&values = filling_.values](const Eigen::VectorXd& v, Eigen::Index max, std::uint32_t& begin, std::uint32_t& size) {
    begin = static_cast<std::uint32_t>(values.size());
    size = static_cast<std::uint32_t>(std::min(v.size(), max));
    values.insert(values.end(), v.data(), v.data() + size);
  };
  append(agent.Belief(), 256, r.belief_begin, r.belief_size);
  append(agent.ActionProbabilities(), 64, r.probabilities_begin, r.probabilities_size);
  if (r.probabilities_size > 0 && model_id < action_means_.size()) {
    const auto& means = action_means_[model_id];
    const auto it = std::find(means.begin(), means.end(), accel_mps2);
    if (it != means.end()) r.action = static_cast<std::int16_t>(it - means.begin());
  }
  r.commanded_accel_mps2 = static_cast<float>(commanded_accel_mps2);
  r.realised_accel_mps2 = static_cast<float>(realised_accel_mps2);
  r.driver = driver;
}

void StepPublisher::PublishEvent(EventKind kind, const std::string& vehicle, double time_s, const std::string& other,
                                 const std::string& detail) {
  const ScopeTimer timer(simulation_thread_s_);
  aida_dds_Event e{};
  CopyBounded(e.vehicle, sizeof e.vehicle, vehicle);
  e.sim_time_ms = Milliseconds(time_s);
  e.kind = static_cast<aida_dds_EventKind>(static_cast<int>(kind));
  CopyBounded(e.other, sizeof e.other, other);
  e.detail = const_cast<char*>(detail.c_str());
  Check(dds_write(event_writer_, &e), kEventTopic);
  if (kind == EventKind::kDetach && sequence_.erase(vehicle) > 0) {
    StepRecord& r = filling_.records.emplace_back();
    CopyBounded(r.vehicle, sizeof r.vehicle, vehicle);
    r.retire = true;
  }
}

}  // namespace aida::dds
