#include "sim/faults.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/pose4.h"

namespace swarmfuse::sim {
namespace {

// Three drones, 10 s at 10 Hz, a range and a detection every sample.
SwarmLog SmallLog() {
  SwarmLog log;
  log.meta.drones = {0, 1, 2};
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    for (DroneId d : log.meta.drones) {
      VioSample v;
      v.t = t;
      v.drone = d;
      v.p = Eigen::Vector3d(t, d, 1);
      v.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 + 0.1 * d, Eigen::Vector3d::UnitZ()));
      v.v = Eigen::Vector3d(1, 0, 0);
      log.vio.push_back(v);
      log.groundtruth.push_back({t, d, v.p, v.q});
    }
    log.uwb.push_back({t, k % 3, (k + 1) % 3, 1.0});
    Detection det;
    det.t = t;
    det.observer = k % 3;
    det.target = (k + 2) % 3;
    det.p = Eigen::Vector3d(2, 0, 0);
    log.detections.push_back(det);
  }
  return log;
}

TEST(FaultsTest, NoFaultLeavesTheLogAsItIs) {
  const SwarmLog log = SmallLog();
  FaultOptions f;
  EXPECT_FALSE(f.Any());
  EXPECT_EQ(f.Describe(), "clean");
  const SwarmLog out = ApplyFaults(log, f, 1);
  ASSERT_EQ(out.vio.size(), log.vio.size());
  ASSERT_EQ(out.uwb.size(), log.uwb.size());
  for (size_t i = 0; i < log.uwb.size(); ++i) EXPECT_EQ(out.uwb[i].range_m, log.uwb[i].range_m);
}

TEST(FaultsTest, ALostDroneStopsAndComesBack) {
  const SwarmLog log = SmallLog();
  FaultOptions f;
  f.lost_drone = 2;
  f.lost_at_s = 3.0;
  f.back_after_s = 4.0;
  EXPECT_EQ(f.Describe(), "drone 2 lost at 3 s, back 4 s later");
  EXPECT_DOUBLE_EQ(FaultTime(f, log), 3.0);
  const SwarmLog out = ApplyFaults(log, f, 1);
  for (const VioSample& s : out.vio) EXPECT_FALSE(s.drone == 2 && s.t >= 3.0 && s.t < 7.0);
  for (const UwbRange& r : out.uwb)
    EXPECT_FALSE((r.from == 2 || r.to == 2) && r.t >= 3.0 && r.t < 7.0);
  for (const Detection& d : out.detections) {
    EXPECT_FALSE((d.observer == 2 || d.target == 2) && d.t >= 3.0 && d.t < 7.0);
  }
  EXPECT_EQ(out.vio.size(), log.vio.size() - 40);
  EXPECT_EQ(out.groundtruth.size(), log.groundtruth.size());
  f.back_after_s = 0;  // never back
  EXPECT_EQ(ApplyFaults(log, f, 1).vio.size(), log.vio.size() - 71);
}

TEST(FaultsTest, OutliersAreThePositiveShareAsked) {
  const SwarmLog log = SmallLog();
  FaultOptions f;
  f.uwb_outlier_rate = 0.2;
  const SwarmLog out = ApplyFaults(log, f, 7);
  int n = 0;
  for (size_t i = 0; i < log.uwb.size(); ++i) {
    const double e = out.uwb[i].range_m - log.uwb[i].range_m;
    EXPECT_TRUE(e == 0 || (e >= 0.3 && e <= 1.5)) << e;
    n += e > 0;
  }
  EXPECT_GT(n, 8);
  EXPECT_LT(n, 36);
  // Deterministic in the seed.
  EXPECT_EQ(ApplyFaults(log, f, 7).uwb[50].range_m, out.uwb[50].range_m);
}

TEST(FaultsTest, FalsePositivesAreExtraDetectionsInView) {
  const SwarmLog log = SmallLog();
  FaultOptions f;
  f.false_positive_rate = 0.5;
  const SwarmLog out = ApplyFaults(log, f, 3);
  EXPECT_GT(out.detections.size(), log.detections.size() + 30);
  for (const Detection& d : out.detections) {
    EXPECT_NE(d.target, d.observer);
    EXPECT_GT(d.p.x(), 0.0);  // ahead of the observer
    EXPECT_LE(d.p.norm(), 6.0 + 1e-9);
  }
}

TEST(FaultsTest, ClockOffsetsSpreadOverTheDrones) {
  const SwarmLog log = SmallLog();
  FaultOptions f;
  f.clock_offset_ms = 50;
  const SwarmLog out = ApplyFaults(log, f, 1);
  std::map<DroneId, double> first;
  for (const VioSample& s : out.vio) first.try_emplace(s.drone, s.t);
  EXPECT_NEAR(first[0], -0.025, 1e-12);
  EXPECT_NEAR(first[1], 0.0, 1e-12);
  EXPECT_NEAR(first[2], 0.025, 1e-12);
  for (size_t i = 1; i < out.vio.size(); ++i) EXPECT_LE(out.vio[i - 1].t, out.vio[i].t);
}

TEST(FaultsTest, VioJumpAndReset) {
  const SwarmLog log = SmallLog();
  FaultOptions f;
  f.vio_drone = 1;
  f.vio_jump_m = 3;
  const SwarmLog jumped = ApplyFaults(log, f, 1);  // at mid flight, t = 5
  for (size_t i = 0; i < log.vio.size(); ++i) {
    const bool moved = log.vio[i].drone == 1 && log.vio[i].t >= 5.0;
    EXPECT_DOUBLE_EQ(jumped.vio[i].p.x() - log.vio[i].p.x(), moved ? 3.0 : 0.0);
  }
  f.vio_jump_m = 0;
  f.vio_reset = true;
  const SwarmLog reset = ApplyFaults(log, f, 1);
  for (const VioSample& s : reset.vio) {
    if (s.drone != 1 || s.t < 5.0) continue;
    // The restarted VIO begins at the origin with zero yaw, then moves on.
    const Pose4 p = Pose4FromPose6(s.p, s.q);
    EXPECT_NEAR(p.yaw(), 0.0, 1e-12);
    EXPECT_NEAR(s.p.norm(), s.t - 5.0, 1e-9);
  }
}

TEST(FaultsTest, RefusesWhatCannotBeApplied) {
  const SwarmLog log = SmallLog();
  FaultOptions f;
  f.lost_drone = 9;
  EXPECT_THROW(ApplyFaults(log, f, 1), std::invalid_argument);
  f = {};
  f.uwb_outlier_rate = 1.5;
  EXPECT_THROW(ApplyFaults(log, f, 1), std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse::sim
