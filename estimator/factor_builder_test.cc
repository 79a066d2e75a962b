#include "estimator/factor_builder.h"

#include <gtest/gtest.h>

namespace swarmfuse {
namespace {

VioSample At(DroneId d, Time t, const Eigen::Vector3d& p) {
  VioSample s;
  s.t = t;
  s.drone = d;
  s.p = p;
  return s;
}

UwbRange Range(Time t, double r, int from_antenna = 0) {
  UwbRange u;
  u.t = t;
  u.from = 0;
  u.to = 1;
  u.range_m = r;
  u.std_m = 0.05;
  u.from_antenna = from_antenna;
  return u;
}

// Drone 0 (k) at the origin, drone 1 at x = 3 flying +x at 1 m/s, both with
// VIO at 100 Hz from t = 0 to 2 s; one keyframe at t = 1 with both drones'
// variables in the graph (drone 1 initialized with the identity alignment).
struct Fixture {
  explicit Fixture(FactorOptions o = FactorOptions{})
      : drones(0),
        frames(0, FrameOptions{}),
        builder(0, std::move(o), HoverPruningOptions::RangePolicy::kDrop, graph, window, drones,
                frames) {
    for (int i = 0; i <= 200; ++i) {
      const Time t = i / 100.0;
      frames.OnMessage({0, t, At(0, t, {0, 0, 0})});
      frames.OnMessage({1, t, At(1, t, {3 + t, 0, 0})});
    }
    drones[1].initialized = true;
    kf.id = 0;
    kf.t = 1.0;
    for (DroneId d : {0, 1}) {
      kf.vio[d] = *frames.VioAt(d, 1.0);
      kf.var[d] = {d, 0};
      kf.hover[d] = false;
      window.anchors()[{d, 0}] = VariableAnchor{kf.vio[d], Eigen::Vector3d::Zero()};
      graph.AddVariable({d, 0}, ToPose4(kf.vio[d]), d == 0);
    }
  }
  SlidingWindowGraph graph;
  Window window;
  DroneStates drones;
  FrameBuilder frames;
  FactorBuilder builder;
  Keyframe kf;
};

TEST(FactorBuilderTest, KeyframeGetsAFewRecentMeasurementsPerPairIncludingTheNewest) {
  Fixture f;
  for (int i = 0; i < 30; ++i) {
    Frame frame;
    frame.t = 0.1 * i;
    frame.ranges = {Range(frame.t, 4.0)};
    f.builder.Collect(frame);
  }
  Frame key;
  key.t = 2.9;
  const auto [ranges, dets] = f.builder.TakeForKeyframe(key);
  ASSERT_EQ(ranges.size(), 4u) << "max_ranges_per_pair";
  EXPECT_DOUBLE_EQ(ranges[0].t, 0.1 * 29);
  for (const auto& r : ranges) EXPECT_GE(r.t, 2.9 - 1.0 - 1e-9) << "max_measurement_age_s";
  EXPECT_TRUE(dets.empty());
  const auto again = f.builder.TakeForKeyframe(key);
  EXPECT_TRUE(again.first.empty()) << "taken once";
}

TEST(FactorBuilderTest, WithoutIntermediateMeasurementsOnlyTheKeyframesOwn) {
  FactorOptions o;
  o.use_intermediate_measurements = false;
  Fixture f(o);
  Frame earlier;
  earlier.ranges = {Range(0.5, 4.0)};
  f.builder.Collect(earlier);
  Frame key;
  key.t = 1.0;
  key.ranges = {Range(1.0, 4.0), Range(0.995, 4.0)};
  EXPECT_EQ(f.builder.TakeForKeyframe(key).first.size(), 2u);
}

TEST(FactorBuilderTest, RangesAreCalibratedAndMovedOntoTheKeyframe) {
  FactorOptions o;
  o.antennas[0] = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0.2, 0)};
  o.range_calibration[{1, 0}] = RangeCalibration{0.3, 1.1};
  Fixture f(o);
  f.builder.MoveOnto(f.kf, {Range(1.25, 4.0, 1)}, {});
  ASSERT_EQ(f.kf.ranges.size(), 1u);
  const RangeObservation& m = f.kf.ranges[0];
  EXPECT_DOUBLE_EQ(m.range_m, 1.1 * 4.0) << "scale of the pair, either order";
  EXPECT_DOUBLE_EQ(m.bias_m, 0.3);
  EXPECT_DOUBLE_EQ(m.sigma_m, 0.05);
  EXPECT_TRUE(m.arm_i.isApprox(Eigen::Vector3d(0, 0.2, 0)));
  EXPECT_TRUE(m.arm_j.isApprox(Eigen::Vector3d(0.25, 0, 0), 1e-9))
      << "drone 1 flew 0.25 m between its keyframe and the range";
  EXPECT_EQ(f.kf.unpruned.residuals, 1) << "one stack for the pair";
}

TEST(FactorBuilderTest, GatesOutliersAndStacksTheRestIntoOneFactor) {
  Fixture f;
  // Drone 1 is 4 m away at t = 1 (3 + t), 4.25 m at 1.25 s.
  f.builder.MoveOnto(f.kf, {Range(1.0, 4.02), Range(1.25, 4.23), Range(1.1, 6.0)}, {});
  f.window.keyframes().push_back(f.kf);
  f.builder.AddFactors(f.window.back(), /*gate=*/true);
  EXPECT_EQ(f.graph.NumFactors(), 1u);
  EXPECT_EQ(f.graph.NumFactors(FactorKind::kMeasurementStack), 1u);
  EXPECT_EQ(f.graph.NumResiduals(), 2u) << "two rows";
  const auto& ranges = f.window.back().ranges;
  ASSERT_TRUE(f.graph.FactorOf(ranges[0].id) && f.graph.FactorOf(ranges[1].id));
  EXPECT_EQ(*f.graph.FactorOf(ranges[0].id), *f.graph.FactorOf(ranges[1].id));
  EXPECT_FALSE(f.graph.FactorOf(ranges[2].id));
  EXPECT_TRUE(f.window.back().refused.count(ranges[2].id)) << "2 m off: beyond uwb_gate_m";
  EXPECT_NEAR(f.builder.RangeError(f.window.back(), ranges[2]), 4.1 - 6.0, 1e-9);
  const auto [sum, n] = f.builder.RawErrors(1);
  EXPECT_EQ(n, 2);
  EXPECT_NEAR(sum, (0.02 * 0.02 + 0.02 * 0.02) / (0.05 * 0.05), 1e-9);
}

TEST(FactorBuilderTest, OneBlockPerMeasurementWithoutStacking) {
  FactorOptions o;
  o.stack_measurements = false;
  o.uwb_loss_long_only = false;
  Fixture f(o);
  f.builder.MoveOnto(f.kf, {Range(1.0, 4.02), Range(1.25, 4.23)}, {});
  f.window.keyframes().push_back(f.kf);
  f.builder.AddFactors(f.window.back(), /*gate=*/true);
  EXPECT_EQ(f.graph.NumFactors(FactorKind::kUwb), 2u);
  EXPECT_EQ(f.window.back().unpruned.residuals, 2);
}

// A long-only range loss needs a stack, which robustifies in-block: a range's
// own block would take the Ceres loss on both sides, silently.
TEST(FactorBuilderTest, LongOnlyRangeLossNeedsStacks) {
  FactorOptions o;
  o.uwb_loss_long_only = true;
  EXPECT_NO_THROW(Fixture{o});
  o.jacobians = JacobianMode::kAutoDiff;  // StackedFactor: in-block, like PairStackFactor
  EXPECT_NO_THROW(Fixture{o});
  o.stack_measurements = false;
  EXPECT_THROW(Fixture{o}, std::invalid_argument);
  o.uwb_loss = {LossKind::kNone, 1.0};  // no loss: nothing to take on one side
  EXPECT_NO_THROW(Fixture{o});
}

}  // namespace
}  // namespace swarmfuse
