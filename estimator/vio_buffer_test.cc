// VioBuffer: time order whatever the arrival order, interpolation (lerp of
// position and velocity, slerp of attitude), extrapolation limits and gaps.
#include "estimator/vio_buffer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/pose4.h"
#include "estimator/vio_jump.h"

namespace swarmfuse {
namespace {

Eigen::Quaterniond YawQ(double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

VioSample Sample(Time t, const Eigen::Vector3d& p, double yaw = 0.0,
                 const Eigen::Vector3d& v = Eigen::Vector3d::Zero()) {
  VioSample s;
  s.t = t;
  s.drone = 3;
  s.p = p;
  s.q = YawQ(yaw);
  s.v = v;
  return s;
}

TEST(VioBufferTest, EmptyBufferHasNothing) {
  VioBuffer b;
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(b.size(), 0u);
  EXPECT_EQ(b.Latest(), nullptr);
  EXPECT_FALSE(b.At(0.0, 1.0, 1.0).has_value());
}

TEST(VioBufferTest, OutOfOrderInsertsAreSorted) {
  VioBuffer b;
  b.Insert(Sample(0.2, {2, 0, 0}));
  b.Insert(Sample(0.0, {0, 0, 0}));
  b.Insert(Sample(0.3, {3, 0, 0}));
  b.Insert(Sample(0.1, {1, 0, 0}));
  ASSERT_EQ(b.size(), 4u);
  ASSERT_NE(b.Latest(), nullptr);
  EXPECT_DOUBLE_EQ(b.Latest()->t, 0.3);
  // Interpolation between every neighbouring pair proves the order.
  for (double t : {0.05, 0.15, 0.25}) {
    auto s = b.At(t, 0.2, 0.0);
    ASSERT_TRUE(s.has_value()) << t;
    EXPECT_NEAR(s->p.x(), 10.0 * t, 1e-12) << t;
    EXPECT_DOUBLE_EQ(s->t, t);
    EXPECT_EQ(s->drone, 3);
  }
}

TEST(VioBufferTest, DuplicateStampReplaces) {
  VioBuffer b;
  b.Insert(Sample(0.0, {0, 0, 0}));
  b.Insert(Sample(0.1, {1, 0, 0}));
  b.Insert(Sample(0.2, {2, 0, 0}));
  b.Insert(Sample(0.1, {5, 0, 0}));  // not the newest
  b.Insert(Sample(0.2, {7, 0, 0}));  // the newest
  ASSERT_EQ(b.size(), 3u);
  EXPECT_DOUBLE_EQ(b.At(0.1, 0.2, 0.0)->p.x(), 5.0);
  EXPECT_DOUBLE_EQ(b.Latest()->p.x(), 7.0);
  EXPECT_DOUBLE_EQ(b.At(0.2, 0.2, 0.0)->p.x(), 7.0);
}

TEST(VioBufferTest, ExactStampsReturnTheSample) {
  VioBuffer b;
  b.Insert(Sample(1.0, {1, 2, 3}, 0.3));
  b.Insert(Sample(1.1, {2, 2, 3}, 0.4));
  auto first = b.At(1.0, 0.2, 0.0);
  ASSERT_TRUE(first.has_value());
  EXPECT_TRUE(first->p.isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_NEAR(YawFromQuaternion(first->q), 0.3, 1e-12);
  // Before the first sample there is nothing to interpolate from.
  EXPECT_FALSE(b.At(0.999, 0.2, 0.0).has_value());
}

TEST(VioBufferTest, InterpolatesPositionVelocityAndSlerpsAttitude) {
  VioBuffer b;
  const Eigen::Quaterniond qa =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()) *
                         Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond qb =
      Eigen::Quaterniond(Eigen::AngleAxisd(1.4, Eigen::Vector3d::UnitZ()) *
                         Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()));
  VioSample a = Sample(0.0, {0, 0, 1}, 0.0, {1, 0, 0});
  a.q = qa;
  VioSample c = Sample(0.1, {1, 2, 3}, 0.0, {3, 2, 0});
  c.q = qb;
  b.Insert(a);
  b.Insert(c);
  for (double u : {0.0, 0.25, 0.5, 0.9}) {
    const double t = 0.1 * u;
    auto s = b.At(t, 0.2, 0.0);
    ASSERT_TRUE(s.has_value());
    EXPECT_TRUE(s->p.isApprox((1 - u) * a.p + u * c.p, 1e-12)) << u;
    EXPECT_TRUE(s->v.isApprox((1 - u) * a.v + u * c.v, 1e-12)) << u;
    EXPECT_NEAR(s->q.angularDistance(qa.slerp(u, qb)), 0.0, 1e-9) << u;
    EXPECT_NEAR(s->q.norm(), 1.0, 1e-12);
  }
  // Pure yaw: half way between 0 and 90° is 45°, not a normalized lerp.
  VioBuffer y;
  y.Insert(Sample(0.0, {0, 0, 0}, 0.0));
  y.Insert(Sample(1.0, {0, 0, 0}, M_PI / 2));
  EXPECT_NEAR(YawFromQuaternion(y.At(0.5, 2.0, 0.0)->q), M_PI / 4, 1e-12);
  EXPECT_NEAR(YawFromQuaternion(y.At(0.25, 2.0, 0.0)->q), M_PI / 8, 1e-12);
}

TEST(VioBufferTest, SlerpTakesTheShortWayAcrossTheYawCut) {
  VioBuffer b;
  b.Insert(Sample(0.0, {0, 0, 0}, 3.0));
  VioSample s = Sample(0.1, {0, 0, 0}, -3.0);
  s.q.coeffs() = -s.q.coeffs();  // same rotation, opposite hemisphere
  b.Insert(s);
  const double yaw = YawFromQuaternion(b.At(0.05, 0.2, 0.0)->q);
  // Half way from 3.0 to −3.0 the short way (through ±π).
  EXPECT_NEAR(std::abs(WrapAngle(yaw - M_PI)), 0.0, 1e-9);
}

TEST(VioBufferTest, ExtrapolatesWithTheLastVelocityUpToTheLimit) {
  VioBuffer b;
  b.Insert(Sample(0.0, {0, 0, 0}, 0.0, {1, 0, 0}));
  b.Insert(Sample(0.1, {0.1, 0, 0}, 0.5, {2, -1, 0.5}));
  auto s = b.At(0.15, 0.2, 0.1);
  ASSERT_TRUE(s.has_value());
  EXPECT_DOUBLE_EQ(s->t, 0.15);
  EXPECT_TRUE(s->p.isApprox(Eigen::Vector3d(0.1 + 0.1, -0.05, 0.025), 1e-12));
  EXPECT_NEAR(YawFromQuaternion(s->q), 0.5, 1e-12);  // attitude held
  EXPECT_TRUE(b.At(0.2 - 1e-9, 0.2, 0.1).has_value());
  EXPECT_FALSE(b.At(0.2 + 1e-6, 0.2, 0.1).has_value());
  EXPECT_FALSE(b.At(0.1 + 1e-6, 0.2, 0.0).has_value());  // no extrapolation allowed
  EXPECT_TRUE(b.At(0.1, 0.2, 0.0).has_value());          // the newest itself
}

TEST(VioBufferTest, DoesNotInterpolateOverGaps) {
  VioBuffer b;
  b.Insert(Sample(0.0, {0, 0, 0}));
  b.Insert(Sample(0.1, {1, 0, 0}));
  b.Insert(Sample(0.6, {2, 0, 0}));  // 0.5 s gap
  b.Insert(Sample(0.7, {3, 0, 0}));
  EXPECT_TRUE(b.At(0.05, 0.2, 0.0).has_value());
  EXPECT_FALSE(b.At(0.3, 0.2, 0.0).has_value());
  EXPECT_FALSE(b.At(0.11, 0.2, 0.0).has_value());
  EXPECT_TRUE(b.At(0.3, 0.5, 0.0).has_value());  // a gap exactly max_gap is fine
  EXPECT_NEAR(b.At(0.35, 0.5, 0.0)->p.x(), 1.5, 1e-12);
  EXPECT_TRUE(b.At(0.65, 0.2, 0.0).has_value());
  // The samples on either side of the gap are still there themselves.
  ASSERT_TRUE(b.At(0.1, 0.2, 0.0).has_value());
  EXPECT_DOUBLE_EQ(b.At(0.1, 0.2, 0.0)->p.x(), 1.0);
  ASSERT_TRUE(b.At(0.6, 0.2, 0.0).has_value());
  EXPECT_DOUBLE_EQ(b.At(0.6, 0.2, 0.0)->p.x(), 2.0);
}

TEST(VioBufferTest, PruneKeepsOneSampleAtOrBefore) {
  VioBuffer b;
  for (int k = 0; k <= 10; ++k) b.Insert(Sample(0.1 * k, {double(k), 0, 0}));
  b.PruneBefore(0.55);
  // 0.5 stays so that 0.55 can still be interpolated.
  auto s = b.At(0.55, 0.2, 0.0);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->p.x(), 5.5, 1e-9);
  EXPECT_FALSE(b.At(0.45, 0.2, 0.0).has_value());
  EXPECT_EQ(b.size(), 6u);
  // Never prunes below two samples.
  b.PruneBefore(100.0);
  EXPECT_EQ(b.size(), 2u);
  EXPECT_DOUBLE_EQ(b.Latest()->t, 1.0);
}

// 100 Hz VIO flying at 1 m/s along y while turning at 0.2 rad/s; from
// sample `jump_at` on, the VIO frame is moved by J (a jump).
std::deque<VioSample> Flight(int jump_at, const Pose4& J) {
  std::deque<VioSample> out;
  for (int i = 0; i < 200; ++i) {
    VioSample s;
    s.t = 0.01 * i;
    s.p = Eigen::Vector3d(0.3, 1.0 * s.t, 1.0);
    s.v = Eigen::Vector3d(0, 1.0, 0);
    s.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * s.t, Eigen::Vector3d::UnitZ()));
    out.push_back(i >= jump_at ? TransformedVio(s, J) : s);
  }
  return out;
}

TEST(VioJumpTest, LocatesAJumpAndItsTransform) {
  const Pose4 J(Eigen::Vector3d(3, 0, 0), 0.0);
  const auto jump = LocateVioJump(Flight(120, J), -1.0, 0.3, 0.2, 0.2);
  ASSERT_TRUE(jump);
  EXPECT_DOUBLE_EQ(jump->t, 1.2);
  EXPECT_NEAR(jump->step_m, 3.0, 1e-9);
  EXPECT_TRUE(jump->J.IsApprox(J, 0.01));
  // A reset: to the origin with zero yaw.
  const auto flight = Flight(1000, Pose4());
  const Pose4 at = ToPose4(flight[150]);
  const auto reset = LocateVioJump(Flight(150, at.Inverse()), -1.0, 0.3, 0.2, 0.2);
  ASSERT_TRUE(reset);
  EXPECT_DOUBLE_EQ(reset->t, 1.5);
  EXPECT_TRUE(reset->J.IsApprox(at.Inverse(), 0.02));
  // Undoing it stitches the stream back.
  const VioSample fixed = TransformedVio(Flight(150, at.Inverse())[160], reset->J.Inverse());
  EXPECT_LT((fixed.p - flight[160].p).norm(), 0.02);
}

TEST(VioJumpTest, SmoothFlightHasNoJump) {
  EXPECT_FALSE(LocateVioJump(Flight(1000, Pose4()), -1.0, 0.3, 0.2, 0.2));
  EXPECT_FALSE(
      LocateVioJump(Flight(120, Pose4(Eigen::Vector3d(0.1, 0, 0), 0.05)), -1.0, 0.3, 0.2, 0.2))
      << "below both thresholds";
  EXPECT_FALSE(LocateVioJump(Flight(120, Pose4(Eigen::Vector3d(3, 0, 0), 0)), 1.2, 0.3, 0.2, 0.2))
      << "not after `after`";
}

TEST(VioBufferTest, TransformFromMovesOnlyLaterSamples) {
  VioBuffer b;
  for (const auto& s : Flight(1000, Pose4())) b.Insert(s);
  b.TransformFrom(1.0, Pose4(Eigen::Vector3d(0, 0, 2), 0));
  EXPECT_DOUBLE_EQ(b.At(0.5, 0.2, 0.1)->p.z(), 1.0);
  EXPECT_DOUBLE_EQ(b.At(1.5, 0.2, 0.1)->p.z(), 3.0);
}

}  // namespace
}  // namespace swarmfuse
