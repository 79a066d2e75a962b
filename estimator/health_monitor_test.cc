#include "estimator/health_monitor.h"

#include <gtest/gtest.h>

#include "factors/uwb_range_factor.h"

namespace swarmfuse {
namespace {

// A window whose keyframe holds `used` ranges 0–1 in the graph and `gated`
// ones refused by the gate.
struct RangesOf {
  RangesOf(int used, int gated) {
    Keyframe kf;
    for (DroneId d : {0, 1}) {
      kf.var[d] = {d, 0};
      graph.AddVariable({d, 0}, Pose4(3.0 * d, 0, 0, 0), d == 0);
    }
    for (int i = 0; i < used + gated; ++i) {
      RangeObservation m;
      m.id = static_cast<MeasurementId>(i + 1);
      m.i = 0;
      m.j = 1;
      m.range_m = 3.0;
      if (i < used) {
        graph.AddFactor(FactorKind::kUwb, MakeUwbRangeCost(m), nullptr, {{0, 0}, {1, 0}}, {m.id});
      } else {
        kf.refused.insert(m.id);
      }
      kf.ranges.push_back(m);
    }
    window.keyframes().push_back(kf);
  }
  Window window;
  SlidingWindowGraph graph;
};

DroneStates OneInitialized() {
  DroneStates s(0);
  s[1].initialized = true;
  return s;
}

std::vector<DroneId> Lost(const HealthMonitor& h, const RangesOf& r, const DroneStates& drones) {
  return h.LostDrones(r.window, r.graph, drones);
}

TEST(HealthMonitorTest, ADroneIsLostWhenTheGatesRefuseEnoughOfItsMeasurements) {
  const HealthMonitor h(HealthOptions{}, InitSensors{});
  const DroneStates drones = OneInitialized();
  EXPECT_TRUE(Lost(h, RangesOf(10, 4), drones).empty()) << "fewer than lost_min_gated";
  EXPECT_TRUE(Lost(h, RangesOf(20, 6), drones).empty()) << "6/26 < 25%";
  EXPECT_EQ(Lost(h, RangesOf(15, 5), drones), std::vector<DroneId>{1});
}

TEST(HealthMonitorTest, IgnoresSensorsNotInUseAndUninitializedDrones) {
  HealthOptions o;
  EXPECT_TRUE(Lost(HealthMonitor(o, {false, true}), RangesOf(0, 9), OneInitialized()).empty());
  EXPECT_TRUE(Lost(HealthMonitor(o, {}), RangesOf(0, 9), DroneStates(0)).empty());
  o.lost_gated_fraction = 0;
  EXPECT_TRUE(Lost(HealthMonitor(o, {}), RangesOf(0, 9), OneInitialized()).empty());
}

TEST(HealthMonitorTest, DivergesAfterConsecutiveBadSolvesOnly) {
  HealthMonitor h(HealthOptions{}, InitSensors{});
  const std::pair<double, int> bad{40.0 * 10, 10}, good{1.0 * 10, 10}, few{1e6, 4};
  EXPECT_FALSE(h.Diverged(1, bad));
  EXPECT_FALSE(h.Diverged(1, bad));
  EXPECT_FALSE(h.Diverged(1, good)) << "resets the count";
  EXPECT_FALSE(h.Diverged(1, bad));
  EXPECT_FALSE(h.Diverged(1, few)) << "too few residuals to judge: resets too";
  EXPECT_FALSE(h.Diverged(1, bad));
  EXPECT_FALSE(h.Diverged(1, bad));
  EXPECT_TRUE(h.Diverged(1, bad)) << "the third in a row";
  h.Reset(1);
  EXPECT_FALSE(h.Diverged(1, bad));
}

}  // namespace
}  // namespace swarmfuse
