#include "estimator/alignment_initializer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace swarmfuse {
namespace {

// Drone 0 (k) hovers at (0, 0, 1) in its VIO frame, which is the world.
// Drone 1 flies along +x; its VIO frame is the world seen through
// kTrue⁻¹, so kTrue is the alignment to find.
const Pose4 kTrue(1.0, -2.0, 0.5, 1.2);

Pose4 World1(int k) { return Pose4(3.0 + 0.5 * k, 1.0, 1.0 + 0.1 * k, 0.3); }

VioSample Sample(DroneId d, Time t, const Pose4& P) {
  VioSample s;
  s.t = t;
  s.drone = d;
  s.p = P.p();
  s.q = Eigen::Quaterniond(Eigen::AngleAxisd(P.yaw(), Eigen::Vector3d::UnitZ()));
  return s;
}

struct Fixture {
  // `n` keyframes, each with a detection of drone 1 by drone 0 when
  // `detections`, and a range (±2 cm alternating) when `ranges`.
  Fixture(int n, bool detections, bool ranges) : drones(0) {
    const Pose4 P0(0, 0, 1, 0);
    for (int k = 0; k < n; ++k) {
      Keyframe kf;
      kf.id = k;
      kf.t = k;
      kf.vio[0] = Sample(0, k, P0);
      kf.vio[1] = Sample(1, k, kTrue.Inverse() * World1(k));
      for (DroneId d : {0, 1}) {
        kf.var[d] = {d, k};
        window.anchors()[{d, k}] = VariableAnchor{kf.vio[d], P0.p()};
      }
      graph.AddVariable({0, k}, P0, /*constant=*/true);
      if (detections) {
        DetectionObservation m;
        m.observer = 0;
        m.target = 1;
        m.z = P0.TransformTo(World1(k).p());
        m.covariance = Eigen::Matrix3d::Identity() * 1e-4;
        kf.detections.push_back(m);
      }
      if (ranges) {
        RangeObservation m;
        m.i = 0;
        m.j = 1;
        m.range_m = (World1(k).p() - P0.p()).norm() + (k % 2 ? 0.02 : -0.02);
        m.sigma_m = 0.05;
        kf.ranges.push_back(m);
      }
      window.keyframes().push_back(kf);
    }
  }
  SlidingWindowGraph graph;
  Window window;
  DroneStates drones;
};

TEST(AlignmentInitializerTest, RecoversTheAlignmentFromDetectionsAtAnyYaw) {
  const Fixture f(6, /*detections=*/true, /*ranges=*/false);
  AlignmentInitializer init(0, InitializationOptions{}, InitSensors{});
  const auto r = init.TryAlignment(1, 6.0, f.window, f.graph, f.drones);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->alignment.IsApprox(kTrue, 1e-4))
      << r->alignment.p().transpose() << " " << r->alignment.yaw();
  EXPECT_LT(r->normalized_cost, 1e-6);
}

TEST(AlignmentInitializerTest, WaitsForEnoughConstraintsAndRetriesOnlyAfterTheInterval) {
  AlignmentInitializer init(0, InitializationOptions{}, InitSensors{});
  const Fixture few(4, true, false);  // 4 detections: min_detections + 2 needs 5
  EXPECT_FALSE(init.TryAlignment(1, 4.0, few.window, few.graph, few.drones));
  const Fixture enough(6, true, false);
  EXPECT_TRUE(init.TryAlignment(1, 4.1, enough.window, enough.graph, enough.drones))
      << "too few constraints is no attempt: no retry interval";
}

TEST(AlignmentInitializerTest, RangesFromOneHoveringDroneAreAmbiguous) {
  // Every rotation of drone 1's track about the vertical through drone 0
  // keeps every range: the best trial has equally good distinct rivals.
  const Fixture f(30, false, true);
  InitializationOptions o;
  o.min_motion_m = 1.0;
  AlignmentInitializer init(0, o, InitSensors{});
  EXPECT_FALSE(init.TryAlignment(1, 30.0, f.window, f.graph, f.drones));
}

TEST(AlignmentInitializerTest, AHeightReferenceHoldsTheAlignmentsZ) {
  const Fixture f(6, true, false);
  InitializationOptions o;
  o.height_offsets = {{0, 0.0}, {1, 0.5}};
  AlignmentInitializer init(0, o, InitSensors{});
  const auto r = init.TryAlignment(1, 6.0, f.window, f.graph, f.drones);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->alignment.p().z(), 0.5, 1e-4);
  o.height_offsets = {{0, 0.0}, {1, 3.0}};  // wrong by 2.5 m at σ 0.1 m
  AlignmentInitializer wrong(0, o, InitSensors{});
  EXPECT_FALSE(wrong.TryAlignment(1, 6.0, f.window, f.graph, f.drones)) << "too costly";
}

TEST(AlignmentInitializerTest, MeasuredFloorsHoldTheAlignmentsZ) {
  // Floors f_d in each VIO frame from the height sensors: T.z = f_k − f_i.
  const Fixture f(6, true, false);
  AlignmentInitializer init(0, InitializationOptions{}, InitSensors{});
  init.SetMeasuredFloors({{0, 0.2}, {1, -0.3}});
  const auto r = init.TryAlignment(1, 6.0, f.window, f.graph, f.drones);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->alignment.p().z(), 0.5, 1e-4);
  AlignmentInitializer wrong(0, InitializationOptions{}, InitSensors{});
  wrong.SetMeasuredFloors({{0, 0.2}, {1, -2.8}});  // wrong by 2.5 m
  EXPECT_FALSE(wrong.TryAlignment(1, 6.0, f.window, f.graph, f.drones)) << "too costly";
  // height_offsets, where given, come first.
  InitializationOptions o;
  o.height_offsets = {{0, 0.0}, {1, 0.5}};
  AlignmentInitializer both(0, o, InitSensors{});
  both.SetMeasuredFloors({{0, 0.2}, {1, -2.8}});
  const auto b = both.TryAlignment(1, 6.0, f.window, f.graph, f.drones);
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->alignment.p().z(), 0.5, 1e-4);
}

TEST(AlignmentInitializerTest, DetectionsAreNotUsedWhenSwitchedOff) {
  const Fixture f(6, true, false);
  AlignmentInitializer init(0, InitializationOptions{}, InitSensors{true, false});
  EXPECT_FALSE(init.TryAlignment(1, 6.0, f.window, f.graph, f.drones));
}

}  // namespace
}  // namespace swarmfuse
