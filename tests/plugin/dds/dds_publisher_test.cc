// The publisher and the monitor's subscriber in one process, over the shipped loopback configuration: the
// simulation thread's steps reach the reader through the writer thread unchanged, in sequence, none
// dropped, with the model, run and event metadata. Also what the TSan build runs for the hand-over.
#include "dds/dds_publisher.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <random>

#include "model_io/agent_factory.h"
#include "subscriber.h"
#include "test_util/model_files.h"
#include "test_util/synthetic_road.h"

namespace aida::dds {
namespace {

// Domains of this test only (the DDS streaming test uses 20..170).
int Domain() { return 180 + static_cast<int>(::getpid() % 40); }

struct Published {
  std::int64_t sim_time_ms;
  float gap_m, commanded_accel_mps2;
  std::vector<float> action_probabilities;
  StepDriver driver;
};

TEST(DdsPublisher, StepsModelsAndEventsArriveInOrderAndUnchanged) {
  UseLoopbackConfigUnlessSet();
  testing::TempDir dir;
  testing::WriteRandomMlpModel(dir / "mlp.json", 3);
  const model_io::ModelFile model = model_io::ReadModelFile(dir / "mlp.json");
  const model_io::AgentFactory factory(model, "mlp.json");

  monitor::Subscriber subscriber(Domain(), /*reliable_steps=*/false);
  std::map<std::string, std::vector<monitor::StepSample>> received;
  std::vector<monitor::ModelInfo> models;
  std::vector<monitor::EventSample> events;
  subscriber.on_step = [&](const monitor::StepSample& s) { received[s.vehicle].push_back(s); };
  subscriber.on_model = [&](const monitor::ModelInfo& m) { models.push_back(m); };
  subscriber.on_event = [&](const monitor::EventSample& e) { events.push_back(e); };

  constexpr int kVehicles = 20, kSteps = 400;
  std::map<std::pair<std::string, std::uint64_t>, Published> published;
  {
    StepPublisher publisher({Domain(), "publisher-test", "synthetic", 7, 0.1});
    const std::uint32_t id = publisher.AddModel("mlp.json", model);
    ASSERT_TRUE(publisher.WaitForSubscriber(10.0));
    // The step writer matched; the model info (reliable, transient-local) arriving shows the metadata
    // writers matched too, so the (volatile) events published next reach the subscriber.
    for (int i = 0; i < 100 && models.empty(); ++i) subscriber.Poll(100);
    ASSERT_EQ(models.size(), 1u);
    std::vector<std::unique_ptr<models::DriverAgent>> agents;
    for (int v = 0; v < kVehicles; ++v) {
      agents.push_back(factory.Make());
      publisher.PublishEvent(EventKind::kAttach, "veh" + std::to_string(v), 0.0);
    }
    std::mt19937_64 rng(11);
    for (int t = 0; t < kSteps; ++t) {
      for (int v = 0; v < kVehicles; ++v) {
        const features::CarFollowingObservation o{10.0 + v + 0.01 * t, -0.5, -0.02, 12.0};
        agents[v]->Observe(o);
        const double a = agents[v]->SampleAcceleration(rng);
        const std::string vehicle = "veh" + std::to_string(v);
        const StepDriver driver{(t + v) % 3 == 0, (t + v) % 5 == 0};
        publisher.PublishStep(vehicle, id, 0.1 * (t + 1), o, *agents[v], a, a, a, driver);
        const Eigen::VectorXd& p = agents[v]->ActionProbabilities();
        published[{vehicle, static_cast<std::uint64_t>(t)}] = {100L * (t + 1), static_cast<float>(o.gap_m), static_cast<float>(a),
                                                               std::vector<float>(p.data(), p.data() + p.size()), driver};
      }
      publisher.Flush();
      subscriber.Poll(0);
    }
    publisher.PublishEvent(EventKind::kDetach, "veh0", 0.1 * kSteps);
    publisher.Flush();
    publisher.WaitUntilWritten();
    EXPECT_EQ(publisher.samples(), kVehicles * kSteps);
    EXPECT_EQ(publisher.dropped_samples(), 0);
    // Drain: until nothing arrived for half a second.
    for (int idle = 0; idle < 5;) idle = subscriber.Poll(100) > 0 ? 0 : idle + 1;
  }

  ASSERT_EQ(models.size(), 1u);
  EXPECT_EQ(models[0].model_type, "bc-mlp");
  EXPECT_EQ(models[0].num_actions, 3u);
  // Events are reliable: every one arrives, in order.
  ASSERT_GE(events.size(), static_cast<std::size_t>(kVehicles + 1));
  int attaches = 0;
  for (const auto& e : events) attaches += e.kind == "attach";
  EXPECT_EQ(attaches, kVehicles);
  // Steps are best effort and keep the last sample per vehicle: what arrives is in order, equal to what was
  // published, and every vehicle's last step arrives (nothing follows it).
  ASSERT_EQ(received.size(), static_cast<std::size_t>(kVehicles));
  long total = 0;
  for (const auto& [vehicle, samples] : received) {
    total += static_cast<long>(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const monitor::StepSample& s = samples[i];
      if (i > 0) {
        EXPECT_GT(s.sequence_number, samples[i - 1].sequence_number) << vehicle;
      }
      const auto it = published.find({vehicle, s.sequence_number});
      ASSERT_NE(it, published.end()) << vehicle << " " << s.sequence_number;
      EXPECT_EQ(s.sim_time_ms, it->second.sim_time_ms);
      EXPECT_EQ(s.gap_m, it->second.gap_m);
      EXPECT_EQ(s.commanded_accel_mps2, it->second.commanded_accel_mps2);
      EXPECT_EQ(s.action_probabilities, it->second.action_probabilities);
      EXPECT_EQ(s.free_road_law, it->second.driver.free_road_law);
      EXPECT_EQ(s.envelope_intervened, it->second.driver.envelope_intervened);
      EXPECT_TRUE(s.belief.empty());
    }
    EXPECT_EQ(samples.back().sequence_number, static_cast<std::uint64_t>(kSteps - 1)) << vehicle;
  }
  std::printf("received %ld of %d step samples\n", total, kVehicles * kSteps);
}

}  // namespace
}  // namespace aida::dds
