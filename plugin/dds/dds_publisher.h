// Publishing what every agent perceives, believes and does on Cyclone DDS (C API; topics in
// aida_topics.idl, QoS per DESIGN.md sec. 7): per-step samples best effort, KEEP_LAST 1 per vehicle and
// volatile, so a slow, stopped or dead subscriber never blocks or slows the simulation; model and run
// metadata reliable and transient-local (KEEP_LAST 1), so a monitor that joins late still learns what it
// is looking at; events reliable, KEEP_LAST 64. Off unless a program is asked to publish.
//
// Step samples are written by a thread of the publisher's own: PublishStep copies the step into the
// current batch (no DDS call, no allocation once the batches have grown), Flush appends the batch to the
// writer thread's queue, and that thread serialises and sends it while the simulation computes the next
// step. The simulation never waits for it: when the queue holds more than kMaxQueuedRecords steps (the
// writer fell far behind), the queued steps are dropped, counted, and visible to subscribers as gaps in
// the sequence numbers.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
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

enum class EventKind { kRunStart = 0, kRunEnd = 1, kAttach = 2, kDetach = 3, kCollision = 4, kIntervention = 5 };

struct PublisherOptions {
  int domain = 0;
  std::string run_id = "aida", scenario;
  std::uint64_t seed = 0;
  double step_s = 0.1;
};

// Who drove a step besides the model (AgentStep's last fields).
struct StepDriver {
  bool free_road_law = false;  // IDM's law drove: the free road, or outside the training support
  bool envelope_intervened = false;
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

  // Announces a model (ModelInfo, written at once); returns its id for PublishStep.
  std::uint32_t AddModel(const std::string& file, const model_io::ModelFile& model);
  // One agent step into the current batch. `agent` gives belief and action distribution; the taken action
  // is the component whose mean equals the commanded acceleration before clipping (`accel_mps2`), -1 for
  // agents without actions.
  void PublishStep(const std::string& vehicle, std::uint32_t model_id, double time_s, const features::CarFollowingObservation& o,
                   const models::DriverAgent& agent, double accel_mps2, double commanded_accel_mps2, double realised_accel_mps2,
                   StepDriver driver = {});
  // Written at once. A DETACH also retires the vehicle's step instance once its last step is sent.
  void PublishEvent(EventKind kind, const std::string& vehicle, double time_s, const std::string& other = {},
                    const std::string& detail = {});

  // Waits until a subscriber matched the step topic, at most `timeout_s`; true when one did. For short runs
  // (discovery over loopback takes about a second, and samples written before it are not delivered).
  bool WaitForSubscriber(double timeout_s);

  // Hands the steps published since the last flush to the writer thread, which sends them (many samples
  // per datagram) and flushes events and metadata too. Call once per simulation step, and between two
  // samples of one vehicle (the step topic keeps only a vehicle's last unsent sample).
  void Flush();

  // Blocks until the writer thread has written every step flushed so far (for final counts).
  void WaitUntilWritten();

  // Step samples written to DDS so far, and those dropped because the writer thread fell behind.
  long samples() const { return samples_.load(); }
  long dropped_samples() const { return dropped_.load(); }
  // Payload bytes of the written step samples (fixed fields plus the sequences), for the bench.
  long payload_bytes() const { return payload_bytes_.load(); }
  // Wall seconds the simulation thread spent inside PublishStep, PublishEvent and Flush: what publishing
  // costs the simulation itself, whatever the machine's speed (a blocking write would show here).
  double simulation_thread_s() const { return simulation_thread_s_; }

 private:
  // One agent step as handed to the writer thread; belief and action probabilities live in the batch's
  // value arena.
  struct StepRecord {
    char vehicle[65];
    bool retire = false;  // not a step: unregister the vehicle's instance
    StepDriver driver;
    std::int16_t action = -1;
    std::uint32_t model_id = 0;
    std::int64_t sim_time_ms = 0;
    std::uint64_t sequence_number = 0;
    float observation[4] = {0, 0, 0, 0};
    float commanded_accel_mps2 = 0, realised_accel_mps2 = 0;
    std::uint32_t belief_begin = 0, belief_size = 0, probabilities_begin = 0, probabilities_size = 0;
  };
  struct StepBatch {
    std::vector<StepRecord> records;
    std::vector<float> values;
    std::vector<std::size_t> flush_points;  // record indices where a later Flush's steps begin
    void clear() {
      records.clear();
      values.clear();
      flush_points.clear();
    }
    void Append(const StepBatch& other);  // other's records after ours, as a separate flush
  };
  // Steps waiting for the writer thread before the oldest are dropped: 64 steps of 1000 vehicles.
  static constexpr std::size_t kMaxQueuedRecords = 64000;

  void PublishRun(bool running);
  void WriterLoop();
  void WriteBatch(StepBatch& batch);  // writer thread

  PublisherOptions options_;
  int participant_ = 0, step_writer_ = 0, model_writer_ = 0, run_writer_ = 0, event_writer_ = 0;
  // Simulation thread: next sequence number per vehicle, action means per model id, the batch being filled.
  std::unordered_map<std::string, std::uint64_t> sequence_;
  std::vector<std::vector<double>> action_means_;
  StepBatch filling_;
  double simulation_thread_s_ = 0;
  // Hand-over: the steps flushed but not yet taken by the writer thread.
  std::mutex mutex_;
  std::condition_variable wake_, written_;
  StepBatch queued_;
  bool stop_ = false, writing_busy_ = false;
  // Writer thread: the batch being written and the registered instance of each vehicle.
  StepBatch writing_;
  std::unordered_map<std::string, std::uint64_t> instances_;
  std::string writer_error_;  // the writer thread's first failure, under mutex_
  std::atomic<long> samples_{0}, dropped_{0}, payload_bytes_{0};
  std::thread writer_;
};

}  // namespace aida::dds
