// SwarmEstimator: keyframe rules, initialization over the full yaw range,
// the gauge, causality, dropouts, missing sensors and anonymous detections.
//
// The tests drive one estimator with a small synthetic swarm built here:
// analytic trajectories, drift-free VIO in known frames, noisy ranges and
// detections. The end-to-end tests (simulator, runner, metrics) are in
// tests/end_to_end/.
#include "estimator/swarm_estimator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <ostream>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "eval/metrics.h"
#include "eval/replay.h"
#include "factors/detection_factor.h"
#include "factors/pair_stack_factor.h"
#include "factors/stacked_factor.h"
#include "factors/uwb_range_factor.h"
#include "sim/comm_model.h"
#include "sim/simulator.h"

namespace swarmfuse {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Quaterniond YawQ(double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

// ---------------------------------------------------------------------------
// A synthetic swarm.

struct SynthDrone {
  DroneId id = 0;
  std::function<Pose4(Time)> world;  // true pose; no roll or pitch
  Pose4 vio_from_world;              // the drone's VIO frame (no drift)
  Time vio_from = 0.0;               // VIO messages only in [vio_from, vio_until]
  Time vio_until = 1e9;
};

struct SynthOptions {
  double duration_s = 15.0;
  double vio_hz = 100.0;
  double uwb_hz = 20.0;  // per pair
  double det_hz = 10.0;  // per ordered pair
  double uwb_std_m = 0.05;
  double det_std_m = 0.03;
  double det_max_range_m = 8.0;
  bool uwb = true;
  bool detections = true;
  bool anonymous = false;
  // Anonymous false positives per image, far from every drone.
  bool false_positives = false;
  uint64_t seed = 7;
};

VioSample VioOf(const SynthDrone& d, Time t) {
  auto vio_pose = [&](Time s) { return d.vio_from_world * d.world(s); };
  const Pose4 P = vio_pose(t);
  const double h = 1e-4;
  VioSample v;
  v.t = t;
  v.drone = d.id;
  v.p = P.p();
  v.q = YawQ(P.yaw());
  v.v = (vio_pose(t + h).p() - vio_pose(t - h).p()) / (2 * h);
  return v;
}

// Truth ^{b_k}P_i.
Pose4 TrueRelative(const SynthDrone& k, const SynthDrone& i, Time t) {
  return Between(k.world(t), i.world(t));
}

// Truth of the alignment T_i: drone i's VIO frame → drone k's.
Pose4 TrueAlignment(const SynthDrone& k, const SynthDrone& i) {
  return k.vio_from_world * i.vio_from_world.Inverse();
}

SwarmLog MakeLog(const std::vector<SynthDrone>& drones, const SynthOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> n01;
  SwarmLog log;
  for (const auto& d : drones) log.meta.drones.push_back(d.id);
  const int64_t n = std::llround(o.duration_s * o.vio_hz);
  for (int64_t k = 0; k <= n; ++k) {
    const Time t = k / o.vio_hz;
    for (const auto& d : drones) {
      const Pose4 w = d.world(t);
      log.groundtruth.push_back({t, d.id, w.p(), YawQ(w.yaw())});
      if (t >= d.vio_from - 1e-9 && t <= d.vio_until + 1e-9) log.vio.push_back(VioOf(d, t));
    }
  }
  if (o.uwb) {
    const int64_t m = std::llround(o.duration_s * o.uwb_hz);
    for (int64_t k = 0; k < m; ++k) {
      int pair = 0;
      for (size_t a = 0; a < drones.size(); ++a) {
        for (size_t b = a + 1; b < drones.size(); ++b, ++pair) {
          const Time t = (k + 0.5) / o.uwb_hz + 0.003 * pair;
          UwbRange r;
          r.t = t;
          r.from = (k % 2 == 0) ? drones[a].id : drones[b].id;
          r.to = (k % 2 == 0) ? drones[b].id : drones[a].id;
          r.range_m =
              (drones[a].world(t).p() - drones[b].world(t).p()).norm() + o.uwb_std_m * n01(rng);
          r.std_m = o.uwb_std_m;
          log.uwb.push_back(r);
        }
      }
    }
  }
  if (o.detections) {
    const int64_t m = std::llround(o.duration_s * o.det_hz);
    for (int64_t k = 0; k < m; ++k) {
      const Time t = (k + 0.25) / o.det_hz;
      for (const auto& obs : drones) {
        const Pose4 Po = obs.world(t);
        for (const auto& tgt : drones) {
          if (tgt.id == obs.id) continue;
          Eigen::Vector3d z = Po.TransformTo(tgt.world(t).p());
          if (z.norm() > o.det_max_range_m) continue;
          Detection d;
          d.t = t;
          d.observer = obs.id;
          d.target = o.anonymous ? kAnonymousDrone : tgt.id;
          d.p = z + o.det_std_m * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
          d.cov = Eigen::Matrix3d::Identity() * o.det_std_m * o.det_std_m;
          log.detections.push_back(d);
        }
        if (o.false_positives) {
          // 2.5 m above the observer: no drone is ever there.
          Detection d;
          d.t = t;
          d.observer = obs.id;
          d.target = kAnonymousDrone;
          d.p = Eigen::Vector3d(0.3, 0.2, 2.5);
          d.cov = Eigen::Matrix3d::Identity() * o.det_std_m * o.det_std_m;
          log.detections.push_back(d);
        }
      }
    }
  }
  return log;
}

// Feeds one estimator its messages on a 100 Hz clock, each as soon as it is
// stamped (no latency), like the runner with a perfect link.
class Driver {
 public:
  Driver(SwarmEstimator* est, const SwarmLog& log) : est_(est), msgs_(eval::BroadcastsOf(log)) {}

  void RunUntil(Time t_end) {
    for (;; ++tick_) {
      const Time now = tick_ * 0.01;
      if (now > t_end + 1e-9) break;
      while (cursor_ < msgs_.size() && msgs_[cursor_].t <= now + 1e-9) {
        est_->OnMessage(msgs_[cursor_++]);
      }
      est_->Advance(now, &solves_);
    }
  }
  Time now() const { return (tick_ - 1) * 0.01; }
  const std::vector<RelativeEstimate>& solves() const { return solves_; }

 private:
  SwarmEstimator* est_;
  std::vector<BroadcastMessage> msgs_;
  size_t cursor_ = 0;
  int64_t tick_ = 0;
  std::vector<RelativeEstimate> solves_;
};

double PosError(const Pose4& a, const Pose4& b) { return (a.p() - b.p()).norm(); }
double YawErrorDeg(const Pose4& a, const Pose4& b) {
  return std::abs(WrapAngle(a.yaw() - b.yaw())) / kDeg;
}

// Two drones flying smooth, non-degenerate loops a few metres apart.
SynthDrone LoopDrone0(const Pose4& vio_from_world = Pose4(1.0, -2.0, 0.3, 0.7)) {
  SynthDrone d;
  d.id = 0;
  d.world = [](Time t) {
    return Pose4(1.5 * std::cos(0.6 * t), 1.0 * std::sin(0.6 * t), 1.5 + 0.7 * std::sin(0.9 * t),
                 0.4 * std::sin(0.3 * t));
  };
  d.vio_from_world = vio_from_world;
  return d;
}

SynthDrone LoopDrone1(double vio_yaw_offset_rad) {
  SynthDrone d;
  d.id = 1;
  d.world = [](Time t) {
    return Pose4(3.5 + 1.2 * std::cos(0.5 * t + 1.0), 0.5 + 1.5 * std::sin(0.7 * t),
                 1.5 + 0.8 * std::sin(0.8 * t + 2.0), 2.0 + 0.6 * std::sin(0.25 * t));
  };
  // Relative to drone 0's frame yaw (0.7), so the true alignment's yaw is
  // exactly −offset.
  d.vio_from_world = Pose4(-3.0, 4.0, -0.5, 0.7 + vio_yaw_offset_rad);
  return d;
}

SynthDrone LoopDrone2() {
  SynthDrone d;
  d.id = 2;
  d.world = [](Time t) {
    return Pose4(-0.5 + 1.0 * std::sin(0.55 * t), 3.5 + 1.0 * std::cos(0.45 * t),
                 1.8 + 0.2 * std::cos(0.7 * t), -1.5 + 0.5 * std::sin(0.35 * t));
  };
  d.vio_from_world = Pose4(2.0, 2.0, 0.2, -2.2);
  return d;
}

SynthDrone Still(DroneId id, const Eigen::Vector3d& p) {
  SynthDrone d;
  d.id = id;
  d.world = [p](Time) { return Pose4(p, 0.0); };
  return d;
}

// Moves along +x at `speed` between t0 and t1, still otherwise.
SynthDrone Mover(DroneId id, const Eigen::Vector3d& p0, double speed, Time t0, Time t1 = 1e9) {
  SynthDrone d;
  d.id = id;
  d.world = [=](Time t) {
    const double s = speed * std::clamp(t - t0, 0.0, t1 - t0);
    return Pose4(p0 + Eigen::Vector3d(s, 0, 0), 0.0);
  };
  return d;
}

EstimatorOptions KeyframeOnlyOptions() {
  EstimatorOptions o;
  o.self = 0;
  o.keyframes.max_interval_s = 0.0;
  o.keyframes.any_drone_motion = false;
  return o;
}

SynthOptions VioOnly(double duration_s) {
  SynthOptions s;
  s.duration_s = duration_s;
  s.uwb = false;
  s.detections = false;
  return s;
}

Detection Det(Time t, DroneId observer, DroneId target) {
  Detection d;
  d.t = t;
  d.observer = observer;
  d.target = target;
  d.p = Eigen::Vector3d(3, 0, 0);
  return d;
}

// ---------------------------------------------------------------------------
// Keyframe rules.

TEST(KeyframeTest, FirstFrameAndEveryNewDroneMakeAKeyframe) {
  SynthDrone d1 = Still(1, {3, 0, 1}), d2 = Still(2, {0, 3, 1});
  d1.vio_from = 2.0;
  d2.vio_from = 3.5;
  const SwarmLog log = MakeLog({Still(0, {0, 0, 1}), d1, d2}, VioOnly(6.0));
  SwarmEstimator est(KeyframeOnlyOptions());
  Driver drv(&est, log);
  EXPECT_EQ(est.NumKeyframes(), 0u);
  EXPECT_EQ(est.NewestKeyframeId(), -1);
  drv.RunUntil(1.0);
  EXPECT_EQ(est.NumKeyframes(), 1u);
  EXPECT_EQ(est.NewestKeyframeId(), 0);
  drv.RunUntil(1.95);
  EXPECT_EQ(est.NumKeyframes(), 1u);
  drv.RunUntil(2.2);  // drone 1 appears at 2.0
  EXPECT_EQ(est.NumKeyframes(), 2u);
  EXPECT_EQ(est.NewestKeyframeId(), 1);
  drv.RunUntil(3.4);
  EXPECT_EQ(est.NumKeyframes(), 2u);
  drv.RunUntil(3.7);  // drone 2 at 3.5
  EXPECT_EQ(est.NumKeyframes(), 3u);
  drv.RunUntil(6.0);
  EXPECT_EQ(est.NumKeyframes(), 3u);
  EXPECT_EQ(est.NewestKeyframeId(), 2);
  EXPECT_FALSE(est.IsInitialized(1));  // no ranges or detections at all
  EXPECT_TRUE(drv.solves().empty());
}

TEST(KeyframeTest, SelfMotionBeyondTd0MakesAKeyframe) {
  // 0.1 m/s from t = 1: 0.4 m (td0) at t = 5, 0.8 m at t = 9.
  const SwarmLog log = MakeLog({Mover(0, {0, 0, 1}, 0.1, 1.0), Still(1, {3, 0, 1})}, VioOnly(10.0));
  SwarmEstimator est(KeyframeOnlyOptions());
  Driver drv(&est, log);
  drv.RunUntil(4.9 + 0.05);
  EXPECT_EQ(est.NumKeyframes(), 1u);
  drv.RunUntil(5.15);
  EXPECT_EQ(est.NumKeyframes(), 2u);
  // Measured from the newest keyframe, not the first.
  drv.RunUntil(8.9 + 0.05);
  EXPECT_EQ(est.NumKeyframes(), 2u);
  drv.RunUntil(9.15);
  EXPECT_EQ(est.NumKeyframes(), 3u);
}

TEST(KeyframeTest, SmallerTd0MakesKeyframesSooner) {
  EstimatorOptions o = KeyframeOnlyOptions();
  o.keyframes.td0_m = 0.2;
  o.keyframes.td1_m = 0.1;
  const SwarmLog log = MakeLog({Mover(0, {0, 0, 1}, 0.1, 1.0), Still(1, {3, 0, 1})}, VioOnly(10.0));
  SwarmEstimator est(o);
  Driver drv(&est, log);
  drv.RunUntil(2.9 + 0.05);
  EXPECT_EQ(est.NumKeyframes(), 1u);
  drv.RunUntil(3.15);
  EXPECT_EQ(est.NumKeyframes(), 2u);
  drv.RunUntil(9.15);
  EXPECT_EQ(est.NumKeyframes(), 5u);  // t ≈ 0, 3, 5, 7, 9
}

struct Td1Case {
  const char* name;
  std::vector<Detection> detections;
  bool keyframe;
};

TEST(KeyframeTest, MotionBeyondTd1NeedsADetectionByOrOfSelf) {
  // Drone 0 moves 0.3 m (between td1 = 0.2 and td0 = 0.4) during [1, 4] s;
  // 0.2 m is reached at t = 3.
  const std::vector<Td1Case> cases = {
      {"no detection", {}, false},
      {"detection by self", {Det(6.0, 0, 1)}, true},
      {"detection of self", {Det(6.0, 1, 0)}, true},
      {"detection between others", {Det(6.0, 1, 2)}, false},
      {"detection before moving td1", {Det(2.5, 0, 1)}, false},
      {"detection just past td1", {Det(3.5, 2, 0)}, true},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    SwarmLog log =
        MakeLog({Mover(0, {0, 0, 1}, 0.1, 1.0, 4.0), Still(1, {3, 0, 1}), Still(2, {0, 3, 1})},
                VioOnly(8.0));
    log.detections = c.detections;
    SwarmEstimator est(KeyframeOnlyOptions());
    Driver drv(&est, log);
    if (!c.detections.empty()) {
      drv.RunUntil(c.detections[0].t - 0.05);
      EXPECT_EQ(est.NumKeyframes(), 1u);
    }
    drv.RunUntil(8.0);
    EXPECT_EQ(est.NumKeyframes(), c.keyframe ? 2u : 1u);
  }
}

TEST(KeyframeTest, OtherDronesMotionCountsOnlyWithAnyDroneMotion) {
  // Drone 1 moves 0.1 m/s from t = 1; drone 0 hovers.
  for (bool any : {false, true}) {
    SCOPED_TRACE(any ? "any_drone_motion" : "self only (paper)");
    const SwarmLog log =
        MakeLog({Still(0, {0, 0, 1}), Mover(1, {3, 0, 1}, 0.1, 1.0)}, VioOnly(8.0));
    EstimatorOptions o = KeyframeOnlyOptions();
    o.keyframes.any_drone_motion = any;
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(4.9 + 0.05);
    EXPECT_EQ(est.NumKeyframes(), 1u);
    drv.RunUntil(8.0);
    EXPECT_EQ(est.NumKeyframes(), any ? 2u : 1u);
  }
}

TEST(KeyframeTest, AnyDroneMotionAppliesTd1WithDetectionsToo) {
  // Drone 1 moves 0.3 m; a detection of drone 1 by drone 2 at t = 6.
  for (bool any : {false, true}) {
    SCOPED_TRACE(any ? "any_drone_motion" : "self only (paper)");
    SwarmLog log =
        MakeLog({Still(0, {0, 0, 1}), Mover(1, {3, 0, 1}, 0.1, 1.0, 4.0), Still(2, {0, 3, 1})},
                VioOnly(8.0));
    log.detections = {Det(6.0, 2, 1)};
    EstimatorOptions o = KeyframeOnlyOptions();
    o.keyframes.any_drone_motion = any;
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(8.0);
    EXPECT_EQ(est.NumKeyframes(), any ? 2u : 1u);
  }
}

TEST(KeyframeTest, MaxIntervalAdvancesAHoveringWindow) {
  const SwarmLog log = MakeLog({Still(0, {0, 0, 1}), Still(1, {3, 0, 1})}, VioOnly(6.0));
  EstimatorOptions o = KeyframeOnlyOptions();
  o.keyframes.max_interval_s = 1.0;
  SwarmEstimator est(o);
  Driver drv(&est, log);
  drv.RunUntil(0.9 + 0.05);
  EXPECT_EQ(est.NumKeyframes(), 1u);
  drv.RunUntil(5.5);  // t = 0, 1, ..., 5
  EXPECT_EQ(est.NumKeyframes(), 6u);
  EXPECT_EQ(est.NewestKeyframeId(), 5);
  // 0 disables it.
  SwarmEstimator never(KeyframeOnlyOptions());
  Driver drv2(&never, log);
  drv2.RunUntil(5.5);
  EXPECT_EQ(never.NumKeyframes(), 1u);
}

TEST(KeyframeTest, WindowIsBoundedAndIdsKeepIncreasing) {
  const SwarmLog log = MakeLog({Still(0, {0, 0, 1}), Still(1, {3, 0, 1})}, VioOnly(6.0));
  EstimatorOptions o = KeyframeOnlyOptions();
  o.keyframes.max_interval_s = 0.5;
  o.keyframes.window_size = 4;
  SwarmEstimator est(o);
  Driver drv(&est, log);
  drv.RunUntil(5.55);  // t = 0, 0.5, ..., 5.5: 12 keyframes made
  EXPECT_EQ(est.NumKeyframes(), 4u);
  EXPECT_EQ(est.NewestKeyframeId(), 11);
  // Only the window's own poses are left in the graph.
  EXPECT_LE(est.graph().NumVariables(), 4u * 2u);
}

TEST(KeyframeTest, RejectsInconsistentThresholds) {
  EstimatorOptions o;
  o.keyframes.td1_m = 0.5;
  o.keyframes.td0_m = 0.4;
  EXPECT_THROW(SwarmEstimator{o}, std::invalid_argument);
  EstimatorOptions w;
  w.keyframes.window_size = 1;
  EXPECT_THROW(SwarmEstimator{w}, std::invalid_argument);
}

// ---------------------------------------------------------------------------
// Initialization over the whole yaw range.

enum class Sensors { kRanges, kDetections, kBoth };

const char* SensorsName(Sensors s) {
  switch (s) {
    case Sensors::kRanges:
      return "ranges";
    case Sensors::kDetections:
      return "detections";
    case Sensors::kBoth:
      return "both";
  }
  return "?";
}

void PrintTo(Sensors s, std::ostream* os) { *os << SensorsName(s); }

SynthOptions WithSensors(Sensors s, double duration_s) {
  SynthOptions o;
  o.duration_s = duration_s;
  o.uwb = s != Sensors::kDetections;
  o.detections = s != Sensors::kRanges;
  return o;
}

struct InitOutcome {
  bool initialized = false;
  double init_t = -1;
  double pos_err_m = 1e9;
  double yaw_err_deg = 1e9;
};

InitOutcome RunInit(double offset_deg, Sensors sensors, const EstimatorOptions& base,
                    double duration_s = 12.0) {
  const SynthDrone d0 = LoopDrone0(), d1 = LoopDrone1(offset_deg * kDeg);
  const SwarmLog log = MakeLog({d0, d1}, WithSensors(sensors, duration_s));
  SwarmEstimator est(base);
  Driver drv(&est, log);
  drv.RunUntil(duration_s);
  InitOutcome out;
  for (const auto& e : est.TakeInitEvents()) {
    if (e.target == 1 && out.init_t < 0) out.init_t = e.t;
  }
  out.initialized = est.IsInitialized(1);
  if (auto T = est.Alignment(1)) {
    const Pose4 truth = TrueAlignment(d0, d1);
    // Where the alignment puts drone 1 now, against the truth: the raw T's
    // translation would amplify yaw errors by the VIO origin's distance.
    const VioSample v1 = VioOf(d1, drv.now());
    out.pos_err_m = PosError(*T * Pose4FromPose6(v1.p, v1.q), truth * Pose4FromPose6(v1.p, v1.q));
    out.yaw_err_deg = YawErrorDeg(*T, truth);
  }
  return out;
}

class YawInitTest : public ::testing::TestWithParam<std::tuple<double, Sensors>> {};

TEST_P(YawInitTest, RecoversTheVioFrameOffset) {
  const auto [offset_deg, sensors] = GetParam();
  EstimatorOptions o;
  o.self = 0;
  const InitOutcome r = RunInit(offset_deg, sensors, o);
  ASSERT_TRUE(r.initialized);
  EXPECT_GE(r.init_t, 0.0);
  EXPECT_LT(r.init_t, 10.0);
  // Ranges alone observe the vertical offset weakly: measured ≈ 8–13 cm and
  // 1° at t = 12 s (identical for every offset); with detections ≈ 1 cm.
  const bool ranges_only = sensors == Sensors::kRanges;
  EXPECT_LT(r.pos_err_m, ranges_only ? 0.2 : 0.05);
  EXPECT_LT(r.yaw_err_deg, ranges_only ? 3.0 : 1.5);
  std::printf("offset %.0f° %s: init at %.2f s, error %.3f m %.2f°\n", offset_deg,
              SensorsName(sensors), r.init_t, r.pos_err_m, r.yaw_err_deg);
}

INSTANTIATE_TEST_SUITE_P(
    Offsets, YawInitTest,
    ::testing::Combine(::testing::Values(-179.0, -90.0, 0.0, 90.0, 135.0, 180.0),
                       ::testing::Values(Sensors::kRanges, Sensors::kDetections, Sensors::kBoth)),
    [](const ::testing::TestParamInfo<YawInitTest::ParamType>& info) {
      const double deg = std::get<0>(info.param);
      std::string name = (deg < 0 ? "minus" : "plus") + std::to_string(int(std::abs(deg)));
      return name + "_" + SensorsName(std::get<1>(info.param));
    });

TEST(YawInitTest, SmallYawAssumptionFailsForLargeOffsets) {
  EstimatorOptions o;
  o.self = 0;
  o.init.small_yaw_assumption = true;
  // Near 0 the assumption holds and it works.
  const InitOutcome small = RunInit(5.0, Sensors::kRanges, o);
  std::printf("small-yaw assumption, offset 5°: init at %.2f s, error %.3f m %.2f°\n", small.init_t,
              small.pos_err_m, small.yaw_err_deg);
  ASSERT_TRUE(small.initialized);
  EXPECT_LT(small.pos_err_m, 0.1);
  EXPECT_LT(small.yaw_err_deg, 3.0);
  // Far from 0 it either never initializes or lands somewhere wrong, where
  // the default (all yaw hypotheses) gets it right.
  for (double deg : {180.0, -150.0}) {
    SCOPED_TRACE(deg);
    const InitOutcome big = RunInit(deg, Sensors::kRanges, o);
    std::printf("small-yaw assumption, offset %.0f°: initialized %d, error %.3f m %.1f°\n", deg,
                big.initialized, big.pos_err_m, big.yaw_err_deg);
    EXPECT_TRUE(!big.initialized || big.pos_err_m > 0.5 || big.yaw_err_deg > 10.0)
        << "pos err " << big.pos_err_m << " yaw err " << big.yaw_err_deg;
  }
}

// Detections reach the keyframe after it, from between keyframes: the
// initialization must move each one by its target's VIO motion since the
// keyframe, as the graph factors do, or fast flight biases it by metres.
TEST(YawInitTest, DetectionsBetweenKeyframesOfFastDrones) {
  SynthDrone d0 = LoopDrone0(), d1 = LoopDrone1(-100 * kDeg);
  for (SynthDrone* d : {&d0, &d1}) {
    d->world = [w = d->world](Time t) { return w(3.0 * t); };  // ≈ 3 m/s
  }
  SynthOptions so = WithSensors(Sensors::kDetections, 6.0);
  so.det_hz = 5.0;
  const SwarmLog log = MakeLog({d0, d1}, so);
  EstimatorOptions o;
  o.self = 0;
  SwarmEstimator est(o);
  Driver drv(&est, log);
  drv.RunUntil(6.0);
  const auto events = est.TakeInitEvents();
  ASSERT_FALSE(events.empty());
  std::printf("fast drones, detections only: init at %.2f s (normalized cost %.2f)\n",
              events.front().t, events.front().normalized_cost);
  EXPECT_LT(events.front().t, 2.0);
  // The fit explains its data down to the noise (measured 0.37; 0.87 when
  // the detections are left at their keyframe's target pose).
  EXPECT_LT(events.front().normalized_cost, 0.6);
  ASSERT_TRUE(est.IsInitialized(1));
  const Pose4 truth = TrueAlignment(d0, d1);
  EXPECT_LT(YawErrorDeg(*est.Alignment(1), truth), 1.0);
  std::vector<RelativeEstimate> pred;
  est.Predict(6.0, &pred);
  ASSERT_EQ(pred.size(), 1u);
  EXPECT_LT(PosError(pred[0].pose, TrueRelative(d0, d1, 6.0)), 0.05);
}

TEST(YawInitTest, OutliersBeforeInitializationDoNotCauseReinitialization) {
  // Gross outliers in the window when drone 1 is initialized: a false
  // detection (identified, 2 m off) and an NLOS range (+1.5 m). The robust
  // initialization ignores them; they must not then enter the graph unchecked
  // and make the health check drop the drone over and over.
  const SynthDrone d0 = LoopDrone0(), d1 = LoopDrone1(120 * kDeg);
  SwarmLog log = MakeLog({d0, d1}, WithSensors(Sensors::kBoth, 10.0));
  Detection fp;
  fp.t = 0.12;
  fp.observer = 0;
  fp.target = 1;
  fp.p = d0.world(fp.t).TransformTo(d1.world(fp.t).p()) + Eigen::Vector3d(0, 2.0, 0);
  fp.cov = Eigen::Matrix3d::Identity() * 9e-4;
  log.detections.push_back(fp);
  for (auto& r : log.uwb) {
    if (r.t > 0.1 && r.t < 0.2) r.range_m += 1.5;
  }
  EstimatorOptions o;
  o.self = 0;
  SwarmEstimator est(o);
  Driver drv(&est, log);
  drv.RunUntil(10.0);
  const auto events = est.TakeInitEvents();
  ASSERT_FALSE(events.empty());
  EXPECT_LT(events.front().t, 1.0);
  for (const auto& e : events) EXPECT_FALSE(e.reinit) << "re-initialized at " << e.t;
  EXPECT_EQ(events.size(), 1u);
  ASSERT_TRUE(est.IsInitialized(1));
  std::vector<RelativeEstimate> pred;
  est.Predict(10.0, &pred);
  ASSERT_EQ(pred.size(), 1u);
  EXPECT_LT(PosError(pred[0].pose, TrueRelative(d0, d1, 10.0)), 0.05);
}

TEST(ReadmissionTest, GatedMeasurementsComeBackAfterAVioJump) {
  // At t = 8 s drone 1's VIO jumps 3 m (a relocalization), the drone does
  // not. Its estimate jumps with it, and the gates then refuse every new
  // range and detection: nothing left in the graph disagrees, so the health
  // check sees nothing wrong. Re-admission lets the refused ones in. (The
  // VIO jump detector, which repairs such a jump at once, is off here.)
  const SynthDrone d0 = LoopDrone0(), d1 = LoopDrone1(60 * kDeg);
  SwarmLog log = MakeLog({d0, d1}, WithSensors(Sensors::kBoth, 20.0));
  for (auto& v : log.vio) {
    if (v.drone == 1 && v.t >= 8.0) v.p += Eigen::Vector3d(3.0, 0.0, 0.0);
  }
  std::map<bool, double> err;
  for (bool readmit : {false, true}) {
    EstimatorOptions o;
    o.self = 0;
    o.health.jump_false_alarm = 0;
    o.health.lost_gated_fraction = readmit ? EstimatorOptions().health.lost_gated_fraction : 0.0;
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(20.0);
    ASSERT_TRUE(est.IsInitialized(1)) << "readmit " << readmit;
    std::vector<RelativeEstimate> pred;
    est.Predict(20.0, &pred);
    ASSERT_EQ(pred.size(), 1u);
    err[readmit] = PosError(pred[0].pose, TrueRelative(d0, d1, 20.0));
  }
  EXPECT_GT(err[false], 0.5);
  EXPECT_LT(err[true], 0.05);
}

TEST(VioJumpRepairTest, AJumpIsFoundAndUndoneAtOnce) {
  // The same 3 m jump, with the jump detector on and re-admission off: the
  // innovation test confirms the step, drone 1's VIO is stitched back and
  // its estimate is right a second later; one health event says so. A jump
  // of drone 0 itself (the observer) is repaired the same way.
  const SynthDrone d0 = LoopDrone0(), d1 = LoopDrone1(60 * kDeg);
  for (DroneId jumped : {1, 0}) {
    SCOPED_TRACE(jumped);
    SwarmLog log = MakeLog({d0, d1}, WithSensors(Sensors::kBoth, 20.0));
    for (auto& v : log.vio) {
      if (v.drone == jumped && v.t >= 8.0) v.p += Eigen::Vector3d(3.0, 0.0, 0.0);
    }
    EstimatorOptions o;
    o.self = 0;
    o.health.lost_gated_fraction = 0.0;
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(9.0);
    const auto events = est.TakeHealthEvents();
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].kind, "vio_jump");
    EXPECT_EQ(events[0].drone, jumped);
    EXPECT_NEAR(events[0].t, 8.0, 0.3);
    for (Time t : {9.0, 20.0}) {
      drv.RunUntil(t);
      std::vector<RelativeEstimate> pred;
      est.Predict(t, &pred);
      ASSERT_EQ(pred.size(), 1u);
      EXPECT_LT(PosError(pred[0].pose, TrueRelative(d0, d1, t)), 0.05) << t;
    }
    EXPECT_TRUE(est.TakeHealthEvents().empty());
  }
}

// ---------------------------------------------------------------------------
// The gauge: drone k's poses are its VIO, held constant; outputs are relative.

TEST(GaugeTest, SelfPosesAreConstantAndEqualItsVio) {
  const SynthDrone d0 = LoopDrone0(), d1 = LoopDrone1(90 * kDeg);
  const SwarmLog log = MakeLog({d0, d1}, WithSensors(Sensors::kBoth, 14.0));
  EstimatorOptions o;
  o.self = 0;
  o.keyframes.window_size = 10;  // so that marginalization runs too
  SwarmEstimator est(o);
  Driver drv(&est, log);
  drv.RunUntil(8.0);
  ASSERT_TRUE(est.IsInitialized(1));
  EXPECT_TRUE(est.Alignment(0)->IsApprox(Pose4()));

  // Every self pose equals drone 0's VIO at one of the 100 Hz frame times.
  auto check_self_vars = [&](std::map<VariableKey, Pose4>* values) {
    int n_self = 0, n_other = 0;
    for (const auto& key : est.graph().Variables()) {
      if (key.drone != 0) {
        ++n_other;
        EXPECT_FALSE(est.graph().IsConstant(key)) << key.ToString();
        continue;
      }
      ++n_self;
      EXPECT_TRUE(est.graph().IsConstant(key)) << key.ToString();
      const Pose4 v = est.graph().Value(key);
      double best = 1e9;
      for (int k = 0; k <= 1400; ++k) {
        const VioSample s = VioOf(d0, k * 0.01);
        best = std::min(best, PosError(v, Pose4FromPose6(s.p, s.q)) +
                                  std::abs(WrapAngle(v.yaw() - YawFromQuaternion(s.q))));
      }
      EXPECT_LT(best, 1e-9) << key.ToString();
      if (values) (*values)[key] = v;
    }
    EXPECT_GT(n_self, 3);
    EXPECT_GT(n_other, 3);
  };
  std::map<VariableKey, Pose4> before;
  check_self_vars(&before);
  EXPECT_LE(est.NumKeyframes(), 10u);

  drv.RunUntil(8.5);  // more solves; some keyframes survive
  std::map<VariableKey, Pose4> after;
  check_self_vars(&after);
  int survived = 0;
  for (const auto& [key, v] : before) {
    auto it = after.find(key);
    if (it == after.end()) continue;
    ++survived;
    EXPECT_TRUE(it->second.IsApprox(v, 0.0)) << key.ToString();  // bit for bit
  }
  EXPECT_GT(survived, 0);
}

TEST(GaugeTest, OutputsAreRelativeToSelfVioWhateverItsFrame) {
  // The same flight seen through two different VIO frames of drone 0: the
  // alignment changes, the relative outputs do not.
  const SynthDrone d1 = LoopDrone1(-120 * kDeg);
  std::vector<std::vector<RelativeEstimate>> predictions;
  std::vector<Pose4> alignments;
  for (const Pose4& frame0 : {Pose4(1.0, -2.0, 0.3, 0.7), Pose4(-6.0, 3.0, -1.0, -2.4)}) {
    const SynthDrone d0 = LoopDrone0(frame0);
    const SwarmLog log = MakeLog({d0, d1}, WithSensors(Sensors::kBoth, 12.0));
    EstimatorOptions o;
    o.self = 0;
    SwarmEstimator est(o);
    Driver drv(&est, log);
    std::vector<RelativeEstimate> pred;
    for (double t = 8.0; t <= 12.0; t += 1.0) {
      drv.RunUntil(t);
      est.Predict(t, &pred);
    }
    ASSERT_EQ(pred.size(), 5u);
    for (const auto& e : pred) {
      EXPECT_EQ(e.observer, 0);
      EXPECT_EQ(e.target, 1);
      EXPECT_EQ(e.kind, RelativeEstimate::Kind::kPrediction);
      const Pose4 truth = TrueRelative(d0, d1, e.t);
      EXPECT_LT(PosError(e.pose, truth), 0.05) << e.t;
      EXPECT_LT(YawErrorDeg(e.pose, truth), 1.0) << e.t;
    }
    // Solve outputs are relative too and stamped at their keyframe.
    ASSERT_FALSE(drv.solves().empty());
    for (const auto& e : drv.solves()) {
      EXPECT_EQ(e.kind, RelativeEstimate::Kind::kSolve);
      EXPECT_NE(e.target, 0);
      if (e.t < 8.0) continue;
      EXPECT_LT(PosError(e.pose, TrueRelative(d0, d1, e.t)), 0.05) << e.t;
    }
    const Pose4 truth_T = TrueAlignment(d0, d1);
    EXPECT_LT(YawErrorDeg(*est.Alignment(1), truth_T), 1.0);
    predictions.push_back(pred);
    alignments.push_back(*est.Alignment(1));
  }
  EXPECT_GT(YawErrorDeg(alignments[0], alignments[1]), 90.0);  // different frames indeed
  for (size_t i = 0; i < predictions[0].size(); ++i) {
    EXPECT_LT(PosError(predictions[0][i].pose, predictions[1][i].pose), 0.03);
  }
}

// ---------------------------------------------------------------------------
// Causality: nothing stamped after t changes an estimate at t.

TEST(NoLookAheadTest, EstimatesUpToTIgnoreDataAfterT) {
  const double T = 7.0, duration = 11.0;
  const std::vector<SynthDrone> drones = {LoopDrone0(), LoopDrone1(150 * kDeg), LoopDrone2()};
  const SwarmLog a = MakeLog(drones, WithSensors(Sensors::kBoth, duration));
  SwarmLog b = a;
  for (auto& v : b.vio) {
    if (v.t > T && v.drone == 1) v.p += Eigen::Vector3d(0.5, -0.3, 0.2);
  }
  for (auto& r : b.uwb) {
    if (r.t > T) r.range_m += 0.7;
  }
  for (auto& d : b.detections) {
    if (d.t > T) d.p += Eigen::Vector3d(0.3, 0.3, 0.0);
  }
  EstimatorOptions base;
  base.solver.num_threads = 1;  // bitwise reproducible solves
  eval::ReplayOptions ro;
  ro.threads = 2;
  // 30 ms latency, and about one packet in seven lost.
  ro.link = [](DroneId from, DroneId to, Time t) -> std::optional<Time> {
    if ((std::llround(t * 1000.0) / 10 + from + 2 * to) % 7 == 0) return std::nullopt;
    return t + 0.03;
  };
  auto factory = [&](DroneId self) {
    EstimatorOptions o = base;
    o.self = self;
    return std::make_unique<SwarmEstimator>(o);
  };
  const eval::ReplayResult ra = eval::Replay(a, factory, ro);
  const eval::ReplayResult rb = eval::Replay(b, factory, ro);

  auto up_to = [&](const eval::ReplayResult& r, bool before) {
    std::vector<RelativeEstimate> out;
    for (const auto& e : r.estimates) {
      const bool early = e.t <= T - base.frames.delay_s + 1e-6;
      if (early == before) out.push_back(e);
    }
    return out;
  };
  const auto ea = up_to(ra, true), eb = up_to(rb, true);
  ASSERT_EQ(ea.size(), eb.size());
  size_t solves = 0;
  std::set<std::pair<DroneId, DroneId>> pairs;
  for (size_t i = 0; i < ea.size(); ++i) {
    ASSERT_EQ(ea[i].observer, eb[i].observer);
    ASSERT_EQ(ea[i].target, eb[i].target);
    ASSERT_EQ(ea[i].kind, eb[i].kind);
    ASSERT_EQ(ea[i].t, eb[i].t);
    EXPECT_EQ(ea[i].pose.ToVector(), eb[i].pose.ToVector())
        << ea[i].observer << "→" << ea[i].target << " at " << ea[i].t;
    solves += ea[i].kind == RelativeEstimate::Kind::kSolve;
    pairs.insert({ea[i].observer, ea[i].target});
  }
  // The comparison covers real output: solves and every pair.
  EXPECT_GT(solves, 20u);
  EXPECT_EQ(pairs.size(), 6u);
  // And the altered data does change the later estimates.
  const auto la = up_to(ra, false), lb = up_to(rb, false);
  double max_diff = 0;
  for (size_t i = 0; i < std::min(la.size(), lb.size()); ++i) {
    if (la[i].observer == lb[i].observer && la[i].target == lb[i].target && la[i].t == lb[i].t) {
      max_diff = std::max(max_diff, PosError(la[i].pose, lb[i].pose));
    }
  }
  EXPECT_GT(max_diff, 0.05);
}

// ---------------------------------------------------------------------------
// Anonymous detections (synthetic, so that every match can be checked).

struct DetectionCensus {
  std::map<std::pair<DroneId, DroneId>, int> per_pair;  // (observer, target) → factors
  double mean_sq_residual = 0;                          // whitened, per component
  int total = 0;
};

// The measurements inside a stack, whichever stack class holds them.
struct StackPart {
  bool detection;  // else a range
  bool reversed;
  int row;
};
std::vector<StackPart> PartsOf(const FactorInfo& info) {
  std::vector<StackPart> out;
  if (const auto* p = dynamic_cast<const PairStackFactor*>(info.cost)) {
    for (size_t i = 0; i < p->num_ranges(); ++i) {
      out.push_back({false, false, static_cast<int>(i)});  // a range is symmetric
    }
    for (size_t i = 0; i < p->num_detections(); ++i) {
      out.push_back({true, p->detection_reversed(i), p->detection_row(i)});
    }
  } else if (const auto* g = dynamic_cast<const StackedFactor*>(info.cost)) {
    for (size_t i = 0; i < g->parts().size(); ++i) {
      const auto& part = g->parts()[i];
      out.push_back({dynamic_cast<const DetectionFactor*>(part.cost.get()) != nullptr,
                     part.reversed, g->row_offset(i)});
    }
  } else {
    ADD_FAILURE() << "a measurement stack of an unknown class";
  }
  return out;
}

DetectionCensus CountDetections(const SwarmEstimator& est) {
  DetectionCensus c;
  double sum = 0;
  for (FactorId f : est.graph().Factors()) {
    const FactorInfo info = est.graph().Factor(f);
    const auto& keys = *info.keys;
    if (info.kind == FactorKind::kDetection) {
      c.per_pair[{keys[0].drone, keys[1].drone}]++;
      sum += est.graph().FactorResidual(f).squaredNorm() / 3.0;
      ++c.total;
    }
    if (info.kind != FactorKind::kMeasurementStack) continue;
    // Detections inside a measurement stack: its rows, part by part.
    const Eigen::VectorXd r = est.graph().FactorResidual(f);
    for (const StackPart& part : PartsOf(info)) {
      if (!part.detection) continue;
      const int a = part.reversed ? 1 : 0;
      c.per_pair[{keys[a].drone, keys[1 - a].drone}]++;
      sum += r.segment<3>(part.row).squaredNorm() / 3.0;
      ++c.total;
    }
  }
  c.mean_sq_residual = c.total ? sum / c.total : 0;
  return c;
}

TEST(AnonymousTest, MatchingRecoversIdentities) {
  const SynthDrone d0 = LoopDrone0(), d1 = LoopDrone1(-60 * kDeg), d2 = LoopDrone2();
  EstimatorOptions o;
  o.self = 0;
  // No gate behind the matching: a wrong identity would show as a factor
  // with a huge residual instead of being quietly dropped.
  o.factors.detection_gate_chi2 = 0;
  o.factors.detection_loss = {LossKind::kNone, 1.0};
  // A window short enough to hold only keyframes after every initialization
  // (anonymous detections wait for it, identified ones do not).
  o.keyframes.window_size = 20;

  std::map<std::string, DetectionCensus> census;
  std::map<std::string, double> err;
  for (const char* mode : {"identified", "anonymous", "anonymous+fp"}) {
    SynthOptions so = WithSensors(Sensors::kBoth, 14.0);
    so.anonymous = std::string(mode) != "identified";
    so.false_positives = std::string(mode) == "anonymous+fp";
    const SwarmLog log = MakeLog({d0, d1, d2}, so);
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(14.0);
    ASSERT_TRUE(est.IsInitialized(1)) << mode;
    ASSERT_TRUE(est.IsInitialized(2)) << mode;
    census[mode] = CountDetections(est);
    std::vector<RelativeEstimate> pred;
    est.Predict(14.0, &pred);
    double e = 0;
    for (const auto& p : pred)
      e = std::max(e, PosError(p.pose, TrueRelative(d0, p.target == 1 ? d1 : d2, 14.0)));
    err[mode] = e;
  }
  const DetectionCensus& id = census["identified"];
  ASSERT_GT(id.total, 20);
  for (const char* mode : {"anonymous", "anonymous+fp"}) {
    SCOPED_TRACE(mode);
    const DetectionCensus& an = census[mode];
    // Every pair that has detections when identified gets them matched.
    for (const auto& [pair, n] : id.per_pair) {
      EXPECT_GE(an.per_pair.count(pair) ? an.per_pair.at(pair) : 0, n * 0.9)
          << pair.first << "→" << pair.second;
    }
    // All of them right: the residuals are as small as with identities
    // (one mismatch between drones ≥ 1 m apart, at σ = 3 cm, would add
    // ≳ 1000/3 to one factor).
    EXPECT_LT(an.mean_sq_residual, 3.0);
    EXPECT_LT(an.mean_sq_residual, 2.0 * id.mean_sq_residual + 0.5);
    EXPECT_LT(err[mode], 0.05);
  }
  EXPECT_LT(err["identified"], 0.05);
}

TEST(AnonymousTest, OwnDetectionsGoOutWithTheirLabels) {
  // What drone 0 broadcasts of its anonymous detections: each once, as it
  // processed it, never another observer's; before it has placed anyone,
  // unlabelled (it cannot judge them); after, only the ones its ID matching
  // labelled, rightly.
  const SynthDrone d0 = LoopDrone0(), d1 = LoopDrone1(-60 * kDeg), d2 = LoopDrone2();
  SynthOptions so = WithSensors(Sensors::kBoth, 14.0);
  so.anonymous = true;
  const SwarmLog log = MakeLog({d0, d1, d2}, so);
  for (const bool broadcast : {true, false}) {
    EstimatorOptions o;
    o.self = 0;
    o.association.broadcast_labels = broadcast;
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(14.0);
    const std::vector<Detection> out = est.TakeOutgoingDetections();
    if (!broadcast) {
      EXPECT_TRUE(out.empty());
      continue;
    }
    ASSERT_TRUE(est.IsInitialized(1) && est.IsInitialized(2));
    Time first = 1e9, last = 0;  // k's first and last placement
    for (const InitEvent& e : est.TakeInitEvents()) first = std::min(first, e.t), last = e.t;
    size_t own_later = 0, labelled = 0;
    for (const Detection& d : log.detections) own_later += d.observer == 0 && d.t > last + 0.2;
    for (const Detection& d : out) {
      ASSERT_EQ(d.observer, 0);
      if (d.target == kAnonymousDrone) {
        EXPECT_LT(d.t, first + 0.2) << "unlabelled after k placed a drone";
        continue;
      }
      ++labelled;
      const SynthDrone& target = d.target == 1 ? d1 : d2;
      EXPECT_LT((d.p - TrueRelative(d0, target, d.t).p()).norm(), 0.2) << "at " << d.t;
    }
    EXPECT_GT(labelled, own_later * 0.9);
    EXPECT_TRUE(est.TakeOutgoingDetections().empty());
  }
}

TEST(AnonymousTest, RangesLabelTheSightingsOfSeveralUnplacedDrones) {
  // Both other drones unplaced and every detection anonymous: a sighting by
  // k is of drone 1 or 2. Ranges alone may not start an initialization here
  // (min_ranges out of reach), so only sightings that their range labels can.
  const SynthDrone d0 = LoopDrone0(), d1 = LoopDrone1(-60 * kDeg), d2 = LoopDrone2();
  SynthOptions so = WithSensors(Sensors::kBoth, 14.0);
  so.anonymous = true;
  const SwarmLog log = MakeLog({d0, d1, d2}, so);
  for (const bool labels : {true, false}) {
    SCOPED_TRACE(labels ? "labelled by range" : "no range labels");
    EstimatorOptions o;
    o.self = 0;
    o.init.min_ranges = 1000000;
    o.init.joint_pairs = false;  // the one-drone path is what labels serve
    if (!labels) o.init.sighting_range_gate_m = 0.0;
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(14.0);
    if (!labels) {
      EXPECT_FALSE(est.IsInitialized(1));
      EXPECT_FALSE(est.IsInitialized(2));
      continue;
    }
    ASSERT_TRUE(est.IsInitialized(1));
    ASSERT_TRUE(est.IsInitialized(2));
    for (const auto& e : est.TakeInitEvents()) EXPECT_LT(e.t, 10.0) << "drone " << e.target;
    std::vector<RelativeEstimate> pred;
    est.Predict(14.0, &pred);
    ASSERT_EQ(pred.size(), 2u);
    for (const auto& p : pred) {
      EXPECT_LT(PosError(p.pose, TrueRelative(d0, p.target == 1 ? d1 : d2, 14.0)), 0.05)
          << "drone " << p.target;
    }
  }
}

// Three drones on the vertices of a triangle that turns about its centre:
// every range is the side, all flight long, so no range tells drone 1's
// sightings from drone 2's. Only the heights and each drone's own view do.
std::vector<SynthDrone> InStepTriangle() {
  std::vector<SynthDrone> out;
  for (int i = 0; i < 3; ++i) {
    SynthDrone d;
    d.id = i;
    d.world = [i](Time t) {
      const double a = 0.35 * t + i * 2.0 * M_PI / 3.0;
      return Pose4(2.0 * std::cos(a), 2.0 * std::sin(a), 1.0 + 0.4 * i, a + M_PI / 2);
    };
    d.vio_from_world = Pose4(0.5 * i, -1.0 + i, 0.1 * i, 0.9 * i - 0.4);
    out.push_back(d);
  }
  return out;
}

TEST(AnonymousTest, DronesFlyingInStepArePlacedTogether) {
  const std::vector<SynthDrone> swarm = InStepTriangle();
  SynthOptions so = WithSensors(Sensors::kBoth, 14.0);
  so.anonymous = true;
  const SwarmLog log = MakeLog(swarm, so);
  for (const bool joint : {true, false}) {
    SCOPED_TRACE(joint ? "joint placement" : "one drone at a time");
    EstimatorOptions o;
    o.self = 0;
    o.init.joint_pairs = joint;
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(14.0);
    if (!joint) {
      EXPECT_FALSE(est.IsInitialized(1));
      EXPECT_FALSE(est.IsInitialized(2));
      continue;
    }
    ASSERT_TRUE(est.IsInitialized(1));
    ASSERT_TRUE(est.IsInitialized(2));
    for (const auto& e : est.TakeInitEvents()) EXPECT_LT(e.t, 6.0) << "drone " << e.target;
    std::vector<RelativeEstimate> pred;
    est.Predict(14.0, &pred);
    ASSERT_EQ(pred.size(), 2u);
    for (const auto& p : pred) {
      EXPECT_LT(PosError(p.pose, TrueRelative(swarm[0], swarm[p.target], 14.0)), 0.05)
          << "drone " << p.target;
    }
  }
}

TEST(AnonymousTest, DetectionsAlonePlaceTwoOtherDronesOnlyTogether) {
  // Detections only, all anonymous. With one other drone, every sighting by
  // k is of it (or clutter): they place it. With two, no range labels them:
  // one drone at a time, nothing is placed and no detection becomes a
  // factor; the joint placement labels them by fitting both drones at once.
  const SynthDrone d0 = LoopDrone0(), d1 = LoopDrone1(30 * kDeg), d2 = LoopDrone2();
  SynthOptions so = WithSensors(Sensors::kDetections, 8.0);
  so.anonymous = true;
  EstimatorOptions o;
  o.self = 0;
  {
    SwarmEstimator est(o);
    Driver drv(&est, MakeLog({d0, d1}, so));
    drv.RunUntil(8.0);
    ASSERT_TRUE(est.IsInitialized(1));
    std::vector<RelativeEstimate> pred;
    est.Predict(8.0, &pred);
    ASSERT_EQ(pred.size(), 1u);
    EXPECT_LT(PosError(pred[0].pose, TrueRelative(d0, d1, 8.0)), 0.05);
    EXPECT_GT(CountDetections(est).total, 20);
  }
  for (const bool joint : {false, true}) {
    SCOPED_TRACE(joint ? "joint placement" : "one drone at a time");
    o.init.joint_pairs = joint;
    SwarmEstimator est(o);
    Driver drv(&est, MakeLog({d0, d1, d2}, so));
    drv.RunUntil(8.0);
    EXPECT_GT(est.NumKeyframes(), 3u);
    if (!joint) {
      EXPECT_FALSE(est.IsInitialized(1));
      EXPECT_FALSE(est.IsInitialized(2));
      EXPECT_EQ(CountDetections(est).total, 0);
      continue;
    }
    ASSERT_TRUE(est.IsInitialized(1));
    ASSERT_TRUE(est.IsInitialized(2));
    std::vector<RelativeEstimate> pred;
    est.Predict(8.0, &pred);
    ASSERT_EQ(pred.size(), 2u);
    for (const auto& p : pred) {
      EXPECT_LT(PosError(p.pose, TrueRelative(d0, p.target == 1 ? d1 : d2, 8.0)), 0.05)
          << "drone " << p.target;
    }
  }
}

// ---------------------------------------------------------------------------
// Hover pruning and measurement stacks.

// Drone 0 (self) flies its loop; drones 1 and 2 hover for the whole run.
std::vector<SynthDrone> TwoHoverers() {
  SynthDrone d1 = Still(1, {3.0, 0.5, 1.2}), d2 = Still(2, {0.5, 3.0, 1.6});
  d1.vio_from_world = Pose4(-3.0, 4.0, -0.5, 2.1);
  d2.vio_from_world = Pose4(2.0, 2.0, 0.2, -2.2);
  return {LoopDrone0(), d1, d2};
}

// No limit on a merged variable's span, nor on k's motion under it (this
// VIO has no drift), so that a hover is one variable.
EstimatorOptions PruningOptions(bool pruning, DroneId self = 0) {
  EstimatorOptions o;
  o.self = self;
  o.keyframes.window_size = 30;
  o.pruning.enabled = pruning;
  o.pruning.max_span_s = 0.0;
  o.pruning.max_self_motion_m = 0.0;
  return o;
}

std::set<VariableKey> VariablesOf(const SwarmEstimator& est, DroneId d) {
  std::set<VariableKey> out;
  for (const auto& k : est.graph().Variables()) {
    if (k.drone == d) out.insert(k);
  }
  return out;
}

// Range and detection parts of the stacks between drones a and b.
struct StackCensus {
  int stacks = 0, ranges = 0, detections = 0;
};
StackCensus StacksBetween(const SwarmEstimator& est, DroneId a, DroneId b) {
  StackCensus c;
  for (FactorId f : est.graph().Factors()) {
    const FactorInfo info = est.graph().Factor(f);
    if (info.kind != FactorKind::kMeasurementStack) continue;
    const auto& keys = *info.keys;
    if (!((keys[0].drone == a && keys[1].drone == b) || (keys[0].drone == b && keys[1].drone == a)))
      continue;
    ++c.stacks;
    for (const StackPart& part : PartsOf(info)) {
      c.ranges += !part.detection;
      c.detections += part.detection;
    }
  }
  return c;
}

TEST(PruningTest, HoveringDronesKeepOneVariableAndNoVioFactor) {
  const auto drones = TwoHoverers();
  const SwarmLog log = MakeLog(drones, WithSensors(Sensors::kBoth, 15.0));
  for (bool pruning : {false, true}) {
    SCOPED_TRACE(pruning ? "pruning" : "no pruning");
    SwarmEstimator est(PruningOptions(pruning));
    Driver drv(&est, log);
    drv.RunUntil(15.0);
    ASSERT_TRUE(est.IsInitialized(1));
    ASSERT_TRUE(est.IsInitialized(2));
    ASSERT_EQ(est.NumKeyframes(), 30u);
    for (DroneId d : {1, 2}) {
      // One pose for the whole window when hovering, one per keyframe otherwise.
      EXPECT_EQ(VariablesOf(est, d).size(), pruning ? 1u : 30u) << "drone " << d;
    }
    // Drone 0 is k (constant), so only the hoverers could have VIO factors.
    if (pruning) {
      EXPECT_EQ(est.graph().NumFactors(FactorKind::kVioMotion), 0u);
    } else {
      EXPECT_EQ(est.graph().NumFactors(FactorKind::kVioMotion), 2u * 29u);
    }
    std::vector<RelativeEstimate> pred;
    est.Predict(15.0, &pred);
    ASSERT_EQ(pred.size(), 2u);
    for (const auto& p : pred) {
      EXPECT_LT(PosError(p.pose, TrueRelative(drones[0], drones[p.target], 15.0)), 0.03)
          << "target " << p.target;
    }
  }
}

TEST(PruningTest, MergedVariablesSpanAtMostMaxSpan) {
  const SwarmLog log = MakeLog(TwoHoverers(), WithSensors(Sensors::kBoth, 15.0));
  for (double span : {1.5, 3.0}) {
    EstimatorOptions o = PruningOptions(true);
    o.pruning.max_span_s = span;
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(15.0);
    const auto [t0, t1] = est.WindowTimes();
    ASSERT_GT(t1 - t0, 2.0 * span);
    for (DroneId d : {1, 2}) {
      // A new variable at least every `span` seconds of the window.
      const double n = static_cast<double>(VariablesOf(est, d).size());
      EXPECT_GE(n, std::floor((t1 - t0) / span)) << "span " << span << " drone " << d;
      EXPECT_LE(n, (t1 - t0) / span + 2.0) << "span " << span << " drone " << d;
    }
  }
}

TEST(PruningTest, MergedVariablesEndWhenDroneKMoves) {
  const SwarmLog log = MakeLog(TwoHoverers(), WithSensors(Sensors::kBoth, 15.0));
  // k = 0 flies ≥ td1 between keyframes: under the default limit every
  // keyframe starts new variables for the hoverers, which now move in k's
  // drifting frame. k = 1 hovers itself: drone 2 is merged, the moving 0 not.
  for (DroneId self : {0, 1}) {
    EstimatorOptions o = PruningOptions(true, self);
    o.pruning.max_self_motion_m = HoverPruningOptions().max_self_motion_m;
    ASSERT_GT(o.pruning.max_self_motion_m, 0.0);
    ASSERT_LT(o.pruning.max_self_motion_m, o.keyframes.td1_m);
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(15.0);
    ASSERT_EQ(est.NumKeyframes(), 30u) << "self " << self;
    for (DroneId d : {0, 1, 2}) {
      if (d == self) continue;
      ASSERT_TRUE(est.IsInitialized(d)) << "self " << self << " drone " << d;
      const size_t expected = (self == 0 || d == 0) ? 30u : 1u;
      EXPECT_EQ(VariablesOf(est, d).size(), expected) << "self " << self << " drone " << d;
    }
  }
}

TEST(PruningTest, RangesBetweenHoverersAreDroppedOrMergedIntoOneStack) {
  const SwarmLog log = MakeLog(TwoHoverers(), WithSensors(Sensors::kBoth, 15.0));
  std::map<HoverPruningOptions::RangePolicy, StackCensus> census;
  for (auto policy :
       {HoverPruningOptions::RangePolicy::kDrop, HoverPruningOptions::RangePolicy::kMerge}) {
    EstimatorOptions o = PruningOptions(true);
    o.pruning.range_policy = policy;
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(15.0);
    ASSERT_TRUE(est.IsInitialized(1) && est.IsInitialized(2));
    census[policy] = StacksBetween(est, 1, 2);
  }
  const StackCensus& drop = census[HoverPruningOptions::RangePolicy::kDrop];
  const StackCensus& merge = census[HoverPruningOptions::RangePolicy::kMerge];
  // The two hoverers share one pair of variables: one block between them.
  EXPECT_EQ(drop.stacks, 1);
  EXPECT_EQ(merge.stacks, 1);
  // Dropping keeps only the ranges of the keyframe that made the variables
  // (none here: it is the first frame, before any range; at most
  // max_ranges_per_pair); merging keeps every keyframe's ranges.
  EXPECT_LE(drop.ranges, 4);
  EXPECT_GT(merge.ranges, 40);
  // Detections are never pruned, only stacked.
  EXPECT_GT(drop.detections, 20);
  EXPECT_EQ(drop.detections, merge.detections);
}

TEST(PruningTest, SolveStatsCountBeforeAndAfterPruning) {
  const SwarmLog log = MakeLog(TwoHoverers(), WithSensors(Sensors::kBoth, 15.0));
  std::map<bool, SolveStats> last;
  for (bool pruning : {false, true}) {
    SwarmEstimator est(PruningOptions(pruning));
    Driver drv(&est, log);
    drv.RunUntil(15.0);
    const auto stats = est.TakeSolveStats();
    ASSERT_FALSE(stats.empty());
    last[pruning] = stats.back();
    EXPECT_EQ(stats.back().variables, static_cast<int>(est.graph().NumFreeVariables()));
  }
  const SolveStats& off = last[false];
  const SolveStats& on = last[true];
  EXPECT_EQ(off.residuals_before_pruning, off.residuals);
  EXPECT_EQ(off.variables_before_pruning, off.variables);
  EXPECT_EQ(off.variables, 2 * 30);
  EXPECT_EQ(on.variables, 2);
  EXPECT_EQ(on.variables_before_pruning, off.variables);
  // What the pruned window would hold unpruned is what the unpruned run holds.
  EXPECT_NEAR(on.residuals_before_pruning, off.residuals, 0.05 * off.residuals);
  // Unpruned: a stack per pair and keyframe (3 × 30) and two VIO factors per
  // keyframe after the first (2 × 29), and the marginal prior. Pruned: only
  // the pairs with the moving drone 0 remain per keyframe, plus the
  // hoverers' one stack; no prior, since only k's constant poses ever leave.
  EXPECT_EQ(off.residuals, 3 * 30 + 2 * 29 + 1);
  EXPECT_EQ(on.residuals, 2 * 30 + 1);
}

TEST(StackingTest, SameEstimateAsOneBlockPerMeasurement) {
  const SynthDrone d0 = LoopDrone0(), d1 = LoopDrone1(130 * kDeg), d2 = LoopDrone2();
  const SwarmLog log = MakeLog({d0, d1, d2}, WithSensors(Sensors::kBoth, 12.0));
  // One block per measurement; analytic stacks (PairStackFactor); autodiff
  // stacks (StackedFactor of autodiff parts).
  enum Config { kSingle, kStacked, kStackedAutodiff };
  std::map<int, std::map<DroneId, Pose4>> align;
  std::map<int, size_t> blocks;
  for (int config : {kSingle, kStacked, kStackedAutodiff}) {
    SCOPED_TRACE(config);
    EstimatorOptions o;
    o.self = 0;
    o.factors.stack_measurements = config != kSingle;
    o.factors.uwb_loss_long_only = false;  // a single block's Ceres loss takes both sides
    if (config == kStackedAutodiff) o.factors.jacobians = JacobianMode::kAutoDiff;
    SwarmEstimator est(o);
    Driver drv(&est, log);
    drv.RunUntil(12.0);
    for (DroneId d : {1, 2}) {
      ASSERT_TRUE(est.IsInitialized(d));
      align[config][d] = *est.Alignment(d);
    }
    blocks[config] = est.graph().NumFactors();
    if (config != kSingle) {
      EXPECT_EQ(est.graph().NumFactors(FactorKind::kUwb), 0u);
      EXPECT_EQ(est.graph().NumFactors(FactorKind::kDetection), 0u);
      EXPECT_GT(est.graph().NumFactors(FactorKind::kMeasurementStack), 0u);
    }
  }
  for (int config : {kStacked, kStackedAutodiff}) {
    for (DroneId d : {1, 2}) {
      EXPECT_LT((align[config][d].p() - align[kSingle][d].p()).norm(), 0.002)
          << "config " << config << " drone " << d;
      EXPECT_LT(std::abs(WrapAngle(align[config][d].yaw() - align[kSingle][d].yaw())), 0.05 * kDeg);
    }
    EXPECT_EQ(blocks[config], blocks[kStacked]);
  }
  EXPECT_LT(blocks[kStacked] * 3, blocks[kSingle]);
}

// ---------------------------------------------------------------------------
// Initialization of drones whose pose ranges only partly observe.

TEST(InitObservabilityTest, StationaryDroneInitializesWithItsYawFree) {
  // Drone 1 never moves: ranges from drone 0's loop fix where it is, not how
  // its VIO frame is turned. Trials that differ only in that yaw put it at
  // the same place and are one answer, not an ambiguity.
  const SynthDrone d0 = LoopDrone0();
  SynthDrone d1 = Still(1, {3.0, 1.0, 1.2});
  d1.vio_from_world = Pose4(0.5, -1.0, 0.2, 2.0);
  const SwarmLog log = MakeLog({d0, d1}, WithSensors(Sensors::kRanges, 20.0));
  EstimatorOptions o;
  o.self = 0;
  SwarmEstimator est(o);
  Driver drv(&est, log);
  drv.RunUntil(20.0);
  const auto events = est.TakeInitEvents();
  ASSERT_FALSE(events.empty()) << "a stationary drone never initialized";
  std::printf("stationary drone: init at %.2f s\n", events.front().t);
  EXPECT_LT(events.front().t, 7.0);  // measured 5.7 s
  std::vector<RelativeEstimate> pred;
  est.Predict(20.0, &pred);
  ASSERT_EQ(pred.size(), 1u);
  const double err = PosError(pred[0].pose, TrueRelative(d0, d1, 20.0));
  std::printf("stationary drone: position error %.3f m\n", err);
  EXPECT_LT(err, 0.05);  // measured 0.023 m
}

// Drone o.self's prediction of its one other drone at t_end, fed the log up
// to then; nullopt when that drone never initialized. *flips: its
// z_mirror_flip events; *init_t: its last initialization.
std::optional<RelativeEstimate> PredictionAt(const SwarmLog& log, const EstimatorOptions& o,
                                             Time t_end, int* flips = nullptr,
                                             Time* init_t = nullptr) {
  SwarmEstimator est(o);
  Driver drv(&est, log);
  drv.RunUntil(t_end);
  for (const auto& e : est.TakeHealthEvents()) {
    if (flips) *flips += e.kind == "z_mirror_flip";
  }
  for (const auto& e : est.TakeInitEvents()) {
    if (init_t) *init_t = e.t;
  }
  std::vector<RelativeEstimate> pred;
  est.Predict(t_end, &pred);
  if (pred.size() != 1) return std::nullopt;
  return pred[0];
}

// Drone 0 circling at 1.7 m, its VIO frame's z origin at that height.
SynthDrone LevelDrone0() {
  SynthDrone d;
  d.id = 0;
  d.world = [](Time t) {
    return Pose4(1.5 * std::cos(0.6 * t), 1.0 * std::sin(0.6 * t), 1.7, 0.4 * std::sin(0.3 * t));
  };
  d.vio_from_world = Pose4(1.0, -2.0, -1.7, 0.7);
  return d;
}

// Drone 1 circling about 3.5 m away at height z(t), its VIO frame's z origin
// at z(0).
SynthDrone LevelDrone1(std::function<double(Time)> z) {
  SynthDrone d;
  d.id = 1;
  d.vio_from_world = Pose4(-3.0, 4.0, -z(0.0), -1.3);
  d.world = [z = std::move(z)](Time t) {
    return Pose4(3.5 + 1.2 * std::cos(0.5 * t + 1.0), 0.5 + 1.5 * std::sin(0.7 * t), z(t),
                 2.0 + 0.6 * std::sin(0.25 * t));
  };
  return d;
}

TEST(InitObservabilityTest, HeightReferenceResolvesTheMirrorOfHorizontalMotion) {
  // Both drones move in horizontal planes, 1.2 m apart in height: every range
  // fits drone 1 above drone 0 as well as below. A height reference (each
  // VIO frame's z origin in a shared height) picks the right side.
  const SynthDrone d0 = LevelDrone0(), d1 = LevelDrone1([](Time) { return 0.5; });
  const SwarmLog log = MakeLog({d0, d1}, WithSensors(Sensors::kRanges, 20.0));
  EstimatorOptions o;
  o.self = 0;
  // world z = VIO z + o_d, and VIO z = world z + vio_from_world.z here.
  o.init.height_offsets = {{0, 1.7}, {1, 0.5}};
  const std::optional<RelativeEstimate> e = PredictionAt(log, o, 20.0);
  ASSERT_TRUE(e.has_value());
  const std::vector<RelativeEstimate> pred = {*e};
  const Pose4 truth = TrueRelative(d0, d1, 20.0);
  std::printf("horizontal motion with a height reference: z %.3f (true %.3f), error %.3f m\n",
              pred[0].pose.p().z(), truth.p().z(), PosError(pred[0].pose, truth));
  // The right side (the mirror is 2.4 m off). After the initialization only
  // the ranges hold z, and they barely see it when Δz is small against the
  // horizontal distance: measured −0.91 for −1.20, position error 0.31 m.
  EXPECT_NEAR(pred[0].pose.p().z(), truth.p().z(), 0.4);
  EXPECT_LT(PosError(pred[0].pose, truth), 0.4);
  // The height prior makes the mirror cost more: not flagged.
  EXPECT_FALSE(pred[0].z_ambiguous);
}

TEST(InitObservabilityTest, VerticalMotionResolvesTheMirrorFromRangesAlone) {
  // Drone 1 climbs and descends by 1 m while both circle: ranges then see
  // the sign of Δz, and the mirror image fits them worse.
  SynthDrone d0 = LoopDrone0(), d1;
  d1.id = 1;
  d1.world = [](Time t) {
    return Pose4(3.5 + 1.2 * std::cos(0.5 * t + 1.0), 0.5 + 1.5 * std::sin(0.7 * t),
                 1.2 + 0.5 * std::sin(0.8 * t), 2.0 + 0.6 * std::sin(0.25 * t));
  };
  d1.vio_from_world = Pose4(-3.0, 4.0, -0.5, -1.3);
  const SwarmLog log = MakeLog({d0, d1}, WithSensors(Sensors::kRanges, 20.0));
  EstimatorOptions o;
  o.self = 0;
  const std::optional<RelativeEstimate> e = PredictionAt(log, o, 20.0);
  ASSERT_TRUE(e.has_value());
  const Pose4 truth = TrueRelative(d0, d1, 20.0);
  std::printf("vertical motion, ranges only: z %.3f (true %.3f), flagged %d\n", e->pose.p().z(),
              truth.p().z(), e->z_ambiguous);
  EXPECT_FALSE(e->z_ambiguous);
  EXPECT_NEAR(e->pose.p().z(), truth.p().z(), 0.3);
  // Off, no estimate is ever flagged, whatever the data.
  o.init.mirror_check_interval_s = -1;
  const std::optional<RelativeEstimate> bare = PredictionAt(log, o, 20.0);
  ASSERT_TRUE(bare.has_value());
  EXPECT_FALSE(bare->z_ambiguous);
}

// Two drones in horizontal planes: drone 0 at 1.7 m, drone 1 at z1, each
// VIO frame with its z origin at its drone's flight height. Drone 1 at
// 1.7 ± 1.2 m gives the same ranges and VIO: only a height sensor (30 Hz,
// floor at world z = 0, σ 2 cm, every 8th sample of drone 1 an obstacle top
// 0.5 m short) tells the two apart.
SwarmLog MirrorLog(double z1, SynthDrone* d0, SynthDrone* d1) {
  *d0 = LevelDrone0();
  *d1 = LevelDrone1([z1](Time) { return z1; });
  SwarmLog log = MakeLog({*d0, *d1}, WithSensors(Sensors::kRanges, 20.0));
  int n = 0;
  for (Time t = 0.0; t <= 20.0; t += 1.0 / 30.0, ++n) {
    for (const SynthDrone* d : {d0, d1}) {
      HeightSample h;
      h.t = t;
      h.drone = d->id;
      h.range_m = d->world(t).p().z() + 0.02 * std::sin(7.3 * n + d->id);
      if (d->id == 1 && n % 8 == 0) h.range_m -= 0.5;
      log.heights.push_back(h);
    }
  }
  return log;
}

// Drone 0's prediction of drone 1 at 20 s, without any height oracle;
// nullopt when drone 1 never initialized.
std::optional<RelativeEstimate> HeightSensorRun(const SwarmLog& log, bool use_height) {
  EstimatorOptions o;
  o.self = 0;
  o.factors.height.use = use_height;
  return PredictionAt(log, o, 20.0);
}

TEST(InitObservabilityTest, HeightSensorResolvesTheMirrorWithoutAnOracle) {
  std::vector<Pose4> without;
  for (double z1 : {0.5, 2.9}) {
    SynthDrone d0, d1;
    const SwarmLog log = MirrorLog(z1, &d0, &d1);
    const Pose4 truth = TrueRelative(d0, d1, 20.0);
    const std::optional<RelativeEstimate> e = HeightSensorRun(log, /*use_height=*/true);
    ASSERT_TRUE(e.has_value()) << "drone 1 at " << z1 << " m never initialized";
    const std::optional<Pose4> with = e->pose;
    // The floors fix the side: the estimate is not flagged.
    EXPECT_FALSE(e->z_ambiguous) << z1;
    std::printf("drone 1 at %.1f m with height sensors: z %.3f (true %.3f), error %.3f m\n", z1,
                with->p().z(), truth.p().z(), PosError(*with, truth));
    // The right side of the mirror (2.4 m away), and z held by the height
    // factors: tighter than the oracle test above, where only the ranges
    // hold z after the start (measured error 0.05 m).
    EXPECT_NEAR(with->p().z(), truth.p().z(), 0.1) << z1;
    EXPECT_LT(PosError(*with, truth), 0.2) << z1;
    const std::optional<RelativeEstimate> bare = HeightSensorRun(log, /*use_height=*/false);
    // Without the sensor nothing tells the sides apart: placed on either
    // (the mirror does not hold the placement back: it is flagged), flagged.
    ASSERT_TRUE(bare.has_value()) << "drone 1 at " << z1 << " m: the mirror held it back";
    EXPECT_TRUE(bare->z_ambiguous) << z1;
    without.push_back(bare->pose);
  }
  // Without the sensor the two logs are one and the same to the estimator:
  // it makes the same of both, on the wrong side for one of them.
  std::printf("the same without height: z %.3f and %.3f\n", without[0].p().z(), without[1].p().z());
  EXPECT_NEAR(without[0].p().z(), without[1].p().z(), 1e-6);
}

TEST(InitObservabilityTest, AClimbPlacesBothMirrorLogsOnTheirSide) {
  // Drone 1 flies level 1.2 m above or below drone 0 (one log and its
  // mirror: the same ranges, at MURP's 1 Hz and σ 9 cm), then climbs 1 m at
  // 40–45 s. Level, the two logs are one to the initializer: it places
  // drone 1 on one side, flagged, in both, so on the wrong side in one; the
  // climb tells them apart and the mirror test flips that one: each log ends
  // on its own side, unflagged. (End to end, with three drones:
  // EndToEndTest.HeightChangeLeavesNoWrongSideUnflagged.)
  int all_flips = 0;
  for (double z1 : {0.5, 2.9}) {
    const SynthDrone d0 = LevelDrone0(), d1 = LevelDrone1([z1](Time t) {
                                           return z1 + std::clamp((t - 40.0) / 5.0, 0.0, 1.0);
                                         });
    // MURP's ranges: 1 Hz, σ 9 cm; at 20 Hz the window solve itself moves
    // drone 1 across once the climb makes the cost one-sided.
    SynthOptions so = WithSensors(Sensors::kRanges, 60.0);
    so.uwb_hz = 1.0;
    so.uwb_std_m = 0.09;
    const SwarmLog log = MakeLog({d0, d1}, so);
    EstimatorOptions o;
    o.self = 0;
    int flips = 0;
    Time init_t = -1;
    const std::optional<RelativeEstimate> e = PredictionAt(log, o, 60.0, &flips, &init_t);
    ASSERT_TRUE(e.has_value()) << z1;
    const std::vector<RelativeEstimate> pred = {*e};
    const Pose4 truth = TrueRelative(d0, d1, 60.0);
    std::printf(
        "drone 1 at %.1f m, then a climb: placed at %.1f s, z %.3f (true %.3f), flagged "
        "%d, %d flip(s)\n",
        z1, init_t, pred[0].pose.p().z(), truth.p().z(), pred[0].z_ambiguous, flips);
    EXPECT_NEAR(pred[0].pose.p().z(), truth.p().z(), 0.3) << z1;
    EXPECT_FALSE(pred[0].z_ambiguous) << z1;
    EXPECT_LT(init_t, 40.0) << z1;  // placed before the climb
    all_flips += flips;
  }
  EXPECT_GE(all_flips, 1);
}

}  // namespace
}  // namespace swarmfuse
