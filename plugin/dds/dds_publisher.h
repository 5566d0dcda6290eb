// Publishing what every agent perceives, believes and does on Cyclone DDS (C API; topics in
// aida_topics.idl, QoS per DESIGN.md sec. 7): per-step samples best effort, KEEP_LAST 1 per vehicle and
// volatile, so a slow, stopped or dead subscriber never blocks or slows the simulation; model and run
// metadata reliable and transient-local (KEEP_LAST 1), so a monitor that joins late still learns what it
// is looking at; events reliable, KEEP_LAST 64. Off unless a program is asked to publish.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "features/car_following_features.h"
#include "model_io/model_file.h"
#include "models/agent.h"

struct dds_qos;  // Cyclone's dds_qos_t

namespace aida::dds {

// The loopback-only Cyclone configuration shipped in plugin/dds/ (only `lo`, no multicast, peer 127.0.0.1).
std::string LoopbackConfigPath();

// Points CYCLONEDDS_URI at the shipped loopback configuration unless the user set one; call before any
// participant is created. Returns the URI in effect.
std::string UseLoopbackConfigUnlessSet();

// Topic names.
inline constexpr const char* kStepTopic = "aida/agent_step";
inline constexpr const char* kModelTopic = "aida/model_info";
inline constexpr const char* kRunTopic = "aida/run_info";
inline constexpr const char* kEventTopic = "aida/event";

// The QoS of each kind of topic, for writers and readers alike (a reader requests what the writer offers):
// steps best effort, volatile, KEEP_LAST 1; metadata reliable, transient-local, KEEP_LAST 1; events
// reliable, volatile, KEEP_LAST 64. The caller owns the result (dds_delete_qos).
enum class TopicKind { kStep, kMetadata, kEvent };
dds_qos* TopicQos(TopicKind kind);

enum class EventKind { kRunStart = 0, kRunEnd = 1, kAttach = 2, kDetach = 3, kCollision = 4 };

struct PublisherOptions {
  int domain = 0;
  std::string run_id = "aida", scenario;
  std::uint64_t seed = 0;
  double step_s = 0.1;
};

class StepPublisher {
 public:
  // Creates the participant, topics and writers and publishes RunInfo and a RUN_START event. Throws
  // InputError (field "dds") when DDS cannot start, e.g. a malformed CYCLONEDDS_URI configuration.
  explicit StepPublisher(PublisherOptions options);
  // Publishes RunInfo(running = false) and RUN_END, waits (at most 1 s) until matched subscribers
  // acknowledged them, then deletes the participant.
  ~StepPublisher();
  StepPublisher(const StepPublisher&) = delete;
  StepPublisher& operator=(const StepPublisher&) = delete;

  // Announces a model (ModelInfo); returns its id for PublishStep.
  std::uint32_t AddModel(const std::string& file, const model_io::ModelFile& model);
  // One agent step. `agent` gives belief and action distribution; the taken action is the component whose
  // mean equals the commanded acceleration before clipping (`accel_mps2`), -1 for agents without actions.
  void PublishStep(const std::string& vehicle, std::uint32_t model_id, double time_s, const features::CarFollowingObservation& o,
                   const models::DriverAgent& agent, double accel_mps2, double commanded_accel_mps2, double realised_accel_mps2);
  void PublishEvent(EventKind kind, const std::string& vehicle, double time_s, const std::string& other = {},
                    const std::string& detail = {});

  // Waits until a subscriber matched the step topic, at most `timeout_s`; true when one did. For short runs
  // (discovery over loopback takes about a second, and samples written before it are not delivered).
  bool WaitForSubscriber(double timeout_s);

  // Sends what was written since the last flush. Writes are batched (one datagram for many samples,
  // instead of a system call per sample); call once per simulation step, and between two samples of one
  // vehicle (the step topic keeps only a vehicle's last unsent sample).
  void Flush();

  long samples() const { return samples_; }
  // Payload bytes of the published step samples (fixed fields plus the sequences), for the bench.
  long payload_bytes() const { return payload_bytes_; }

 private:
  void PublishRun(bool running);

  PublisherOptions options_;
  int participant_ = 0, step_writer_ = 0, model_writer_ = 0, run_writer_ = 0, event_writer_ = 0;
  std::unordered_map<std::string, std::uint64_t> sequence_;
  std::vector<std::vector<double>> action_means_;  // per model id
  std::vector<float> belief_, probabilities_;
  long samples_ = 0, payload_bytes_ = 0;
};

}  // namespace aida::dds
