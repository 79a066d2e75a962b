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

// Ranges from drone d (truly at `truth`, predicted at `predicted`) to four
// anchors, with σ 0.1 m noise-free; every `outlier_every`-th is 1 m long.
std::vector<InnovationRow> RangeRows(const Eigen::Vector3d& predicted, const Eigen::Vector3d& truth,
                                     int outlier_every = 0) {
  const std::vector<Eigen::Vector3d> anchors{
      {4, 0, 1}, {0, 4, 1.5}, {-4, 1, 0.5}, {1, -4, 2}, {3, 3, 0}};
  std::vector<InnovationRow> rows;
  for (int rep = 0; rep < 4; ++rep) {
    for (const auto& b : anchors) {
      InnovationRow r;
      r.a = predicted;
      r.b = b;
      r.range = (truth - b).norm();
      if (outlier_every > 0 && rows.size() % outlier_every == 0) r.range += 1.0;
      r.sigma = 0.1;
      rows.push_back(r);
    }
  }
  return rows;
}

TEST(HealthMonitorTest, InnovationTestFindsTheShiftThatTheRangesCallFor) {
  const HealthMonitor h(HealthOptions{}, InitSensors{});
  const Eigen::Vector3d p(0.5, 0.2, 1.0);
  const Innovation quiet = h.TestInnovation(RangeRows(p, p + Eigen::Vector3d(0.05, -0.03, 0)));
  EXPECT_FALSE(quiet.significant) << quiet.chi2;
  EXPECT_EQ(quiet.rows, 20);
  // A 3 m VIO jump along x: the ranges put the drone 3 m back.
  const Innovation jump = h.TestInnovation(RangeRows(p + Eigen::Vector3d(3, 0, 0), p));
  EXPECT_TRUE(jump.significant) << jump.chi2;
  EXPECT_LT((jump.shift - Eigen::Vector3d(-3, 0, 0)).norm(), 0.05);
  // 20% NLOS outliers (1 m) make no jump.
  const Innovation nlos = h.TestInnovation(RangeRows(p, p, 5));
  EXPECT_FALSE(nlos.significant) << nlos.chi2;
  EXPECT_LT(nlos.shift.norm(), 0.1);
  // Too few rows say nothing; the test can be switched off.
  auto rows = RangeRows(p + Eigen::Vector3d(3, 0, 0), p);
  rows.resize(kMinHealthResiduals - 1);
  EXPECT_FALSE(h.TestInnovation(rows).significant);
  HealthOptions off;
  off.jump_false_alarm = 0;
  EXPECT_FALSE(HealthMonitor(off, {})
                   .TestInnovation(RangeRows(p + Eigen::Vector3d(3, 0, 0), p))
                   .significant);
}

TEST(HealthMonitorTest, InnovationTestUsesDetections) {
  const HealthMonitor h(HealthOptions{}, InitSensors{});
  // Drone d detected by five observers (yaw 0.3) 1.2 m off its prediction.
  const Eigen::Matrix3d Rt = YawRotation(0.3).transpose();
  std::vector<InnovationRow> rows;
  for (int i = 0; i < 5; ++i) {
    InnovationRow r;
    r.is_range = false;
    r.e = Rt * Eigen::Vector3d(1.2, 0, 0);  // predicted − measured
    r.J = Rt;                               // d is the target
    r.L = Eigen::Matrix3d::Identity() / 0.1;
    rows.push_back(r);
  }
  const Innovation in = h.TestInnovation(rows);
  EXPECT_TRUE(in.significant) << in.chi2;
  EXPECT_LT((in.shift - Eigen::Vector3d(-1.2, 0, 0)).norm(), 1e-6);
  for (auto& r : rows) r.e *= 0.1;  // 12 cm: within the prediction's σ
  EXPECT_FALSE(h.TestInnovation(rows).significant);
}

TEST(HealthMonitorTest, ReportsASilentStreamOnceAndItsReturn) {
  HealthMonitor h(HealthOptions{}, InitSensors{});
  EXPECT_FALSE(h.CheckStream(3, 10.0, 10.5));
  const auto silent = h.CheckStream(3, 10.0, 11.2);
  ASSERT_TRUE(silent);
  EXPECT_EQ(silent->kind, "silent");
  EXPECT_EQ(silent->drone, 3);
  EXPECT_DOUBLE_EQ(silent->value, 10.0);
  EXPECT_NE(silent->message.find("silent since t = 10.00 s"), std::string::npos);
  EXPECT_FALSE(h.CheckStream(3, 10.0, 25.0)) << "reported once";
  const auto back = h.CheckStream(3, 30.0, 30.05);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->kind, "back");
  EXPECT_FALSE(h.CheckStream(3, 30.1, 30.15));
}

TEST(HealthMonitorTest, WarnsOfStampsAheadAndOfAnInconsistentClockOffset) {
  HealthMonitor h(HealthOptions{}, InitSensors{});
  // 9 s of messages at 50 Hz from drones 1–4, 20–25 ms late; drone 4's
  // stamps run 30 ms ahead (they arrive 5–10 ms before their time).
  for (int i = 0; i < 450; ++i) {
    const Time now = 0.02 * i;
    for (DroneId d : {1, 2, 3, 4}) {
      const double delay = 0.02 + 0.005 * ((i + d) % 2) - (d == 4 ? 0.03 : 0.0);
      h.OnArrival(d, now - delay, now);
    }
    for (const auto& e : h.CheckClocks(now)) {
      ADD_FAILURE() << "no window closed yet: " << e.message;
    }
  }
  const auto events = h.CheckClocks(12.0);
  ASSERT_EQ(events.size(), 2u);
  for (const auto& e : events) EXPECT_EQ(e.drone, 4);
  EXPECT_EQ(events[0].kind, "clock_ahead");
  EXPECT_NEAR(events[0].value, 0.01, 1e-9);
  EXPECT_EQ(events[1].kind, "clock_offset");
  EXPECT_NEAR(events[1].value, 0.03, 1e-9);
  // Warned once: the next window says nothing new.
  for (int i = 0; i < 600; ++i) h.OnArrival(4, 12.0 + 0.02 * i + 0.05, 12.0 + 0.02 * i);
  for (int i = 0; i < 600; ++i) h.OnArrival(1, 12.0 + 0.02 * i - 0.02, 12.0 + 0.02 * i);
  for (int i = 0; i < 600; ++i) h.OnArrival(2, 12.0 + 0.02 * i - 0.02, 12.0 + 0.02 * i);
  for (const auto& e : h.CheckClocks(24.0)) ADD_FAILURE() << e.message;
}

TEST(HealthMonitorTest, ConsistentClocksRaiseNoWarning) {
  HealthMonitor h(HealthOptions{}, InitSensors{});
  for (int i = 0; i < 600; ++i) {
    const Time now = 0.02 * i;
    for (DroneId d : {1, 2, 3, 4}) h.OnArrival(d, now - 0.015 - 0.01 * ((i * d) % 3) / 2.0, now);
  }
  EXPECT_TRUE(h.CheckClocks(12.0).empty());
}

}  // namespace
}  // namespace swarmfuse
