// The monitor's loss accounting by sequence number (aida-monitor/subscriber.h).
#include <gtest/gtest.h>

#include "aida-monitor/subscriber.h"

namespace aida::monitor {
namespace {

TEST(SequenceLoss, CountsGapsAndTheStartOfVehiclesBornWhileMonitoring) {
  SequenceLoss loss;
  VehicleStats present, born;
  // A vehicle already driving when the monitor joined: its first received sample is number 500.
  loss.Observe(present, 500, 10000);
  loss.Observe(present, 501, 10100);
  loss.Observe(present, 504, 10400);  // 502, 503 lost
  EXPECT_EQ(present.received, 3u);
  EXPECT_EQ(present.lost, 2u);
  // A vehicle that departs later: its samples 0..6 were published while we listened, only 7 arrived first.
  loss.Observe(born, 7, 10500);
  loss.Observe(born, 8, 10600);
  EXPECT_EQ(born.received, 2u);
  EXPECT_EQ(born.lost, 7u);
  // Reordered or repeated samples are not losses.
  loss.Observe(present, 503, 10300);
  EXPECT_EQ(present.lost, 2u);
}

TEST(SequenceLoss, VehiclesOfTheFirstReceivedStepCountFromTheirFirstSample) {
  SequenceLoss loss;
  VehicleStats a, b;
  loss.Observe(a, 40, 5000);
  loss.Observe(b, 90, 5000);  // same step as the first sample: present at join
  EXPECT_EQ(a.lost + b.lost, 0u);
}

}  // namespace
}  // namespace aida::monitor
