#include "factors/pair_stack_factor.h"

#include <gtest/gtest.h>

#include <random>

#include "factors/factor_test_util.h"
#include "factors/loss.h"
#include "factors/stacked_factor.h"
#include "tests/testing/jacobian_check.h"

namespace swarmfuse {
namespace {

using testing::Block;
using testing::RandomPose;
using testing::RandomVector;

// Between drone 0's pose a (x_a) and drone 1's b.
struct Case {
  std::vector<RangeObservation> ranges;
  std::vector<DetectionObservation> detections;
};

// Ranges and detections in both directions, some of them outliers.
Case MakeCase(std::mt19937& rng, const Pose4& a, const Pose4& b) {
  Case c;
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 4; ++i) {
    const bool reversed = i % 2 == 1;
    RangeObservation m;
    m.i = reversed ? 1 : 0;
    m.j = reversed ? 0 : 1;
    m.arm_i = RandomVector(rng, 0.3);
    m.arm_j = RandomVector(rng, 0.3);
    m.sigma_m = 0.1;
    m.bias_m = 0.05;
    const Pose4& pi = reversed ? b : a;
    const Pose4& pj = reversed ? a : b;
    m.range_m = UwbPredictedRange(pi, pj, m.arm_i, m.arm_j) + m.bias_m + 0.1 * n(rng) +
                (i == 3 ? 2.0 : 0.0);
    c.ranges.push_back(m);
  }
  for (int i = 0; i < 3; ++i) {
    const bool reversed = i == 1;
    const Pose4& po = reversed ? b : a;
    const Pose4& pt = reversed ? a : b;
    const Eigen::Vector3d z = PredictDetection(po, pt, Eigen::Vector3d(0.05, 0, 0)) +
                              0.03 * RandomVector(rng, 1.0) +
                              (i == 2 ? RandomVector(rng, 1.0) : Eigen::Vector3d::Zero());
    Eigen::Matrix3d cov = 0.002 * Eigen::Matrix3d::Identity();
    cov(0, 1) = cov(1, 0) = 0.0005;
    DetectionObservation d = MakeDetectionObservation(z, cov, Eigen::Vector3d(0.05, 0, 0));
    d.observer = reversed ? 1 : 0;
    d.target = reversed ? 0 : 1;
    c.detections.push_back(d);
  }
  return c;
}

// The same measurements as a StackedFactor of the single factors.
std::unique_ptr<StackedFactor> Generic(const Case& c,
                                       const std::shared_ptr<const ceres::LossFunction>& rl,
                                       const std::shared_ptr<const ceres::LossFunction>& dl,
                                       bool range_loss_long_only = false) {
  std::vector<StackedFactor::Part> parts;
  for (const auto& r : c.ranges) {
    parts.push_back({std::make_shared<UwbRangeFactor>(r), rl, r.i != 0, range_loss_long_only});
  }
  for (const auto& d : c.detections) {
    parts.push_back({std::make_shared<DetectionFactor>(d), dl, d.observer != 0});
  }
  return std::make_unique<StackedFactor>(parts);
}

TEST(PairStackFactor, EqualsTheStackOfSingleFactors) {
  std::mt19937 rng(21);
  const LossOptions cauchy{LossKind::kCauchy, 2.0}, huber{LossKind::kHuber, 2.0};
  for (int k = 0; k < 100; ++k) {
    const Pose4 a = RandomPose(rng, k), b = RandomPose(rng, k + 1);
    const Case c = MakeCase(rng, a, b);
    for (int variant = 0; variant < 3; ++variant) {
      const bool robust = variant > 0, long_only = variant == 2;
      const LossOptions rl = robust ? cauchy : LossOptions{}, dl = robust ? huber : LossOptions{};
      const PairStackFactor f(0, c.ranges, c.detections, rl, dl, long_only);
      // The generic stack with Ceres' own loss objects.
      const auto g = Generic(c, MakeLoss(rl), MakeLoss(dl), long_only);
      ASSERT_EQ(f.num_residuals(), g->num_residuals());
      auto xa = Block(a), xb = Block(b);
      xa[0] += 0.1;
      xb[3] -= 0.05;
      const auto ef = testing::EvaluateCost(f, {xa, xb});
      const auto eg = testing::EvaluateCost(*g, {xa, xb});
      ASSERT_TRUE(ef.ok && eg.ok);
      EXPECT_LT((ef.residuals - eg.residuals).cwiseAbs().maxCoeff(), 1e-12);
      for (int blk = 0; blk < 2; ++blk) {
        EXPECT_LT(testing::RelativeError(ef.jacobians[blk], eg.jacobians[blk]), 1e-12);
      }
    }
  }
}

TEST(PairStackFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(22);
  const LossOptions cauchy{LossKind::kCauchy, 2.0}, huber{LossKind::kHuber, 2.0};
  for (int k = 0; k < 100; ++k) {
    const Pose4 a = RandomPose(rng, k), b = RandomPose(rng, k + 1);
    const Case c = MakeCase(rng, a, b);
    const PairStackFactor f(0, c.ranges, c.detections, cauchy, huber);
    auto xb = Block(b);
    xb[1] += 0.2;
    EXPECT_CORRECT_COST_JACOBIANS(f, std::vector<std::vector<double>>({Block(a), xb}), 1e-6);
  }
}

// The range kernel applies the stack's loss itself (so that it never reads
// its Jacobian back); bit for bit what the kernel then RobustifyPairPart<1>
// give, outliers and inliers alike.
TEST(PairStackFactor, RangeKernelLossEqualsRobustifyPartBitwise) {
  std::mt19937 rng(23);
  std::normal_distribution<double> e(0.0, 3.0);  // whitened errors of up to ~10σ
  const InlineLoss cauchy({LossKind::kCauchy, 2.0});
  for (int k = 0; k < 200; ++k) {
    const Pose4 a = RandomPose(rng, k), b = RandomPose(rng, k + 1);
    const Vector4 xa = a.ToVector(), xb = b.ToVector();
    const Eigen::Vector3d arm_a(0.1, -0.05, 0.02), arm_b(-0.03, 0.08, 0.0);
    const double range = (a.p() + a.R() * arm_a - b.p() - b.R() * arm_b).norm() + 0.1 * e(rng);
    double r1, r2, ja1[4], jb1[4], ja2[4], jb2[4];
    const Eigen::Vector3d ra = internal::RotateYaw(std::cos(xa[3]), std::sin(xa[3]), arm_a);
    const Eigen::Vector3d rb = internal::RotateYaw(std::cos(xb[3]), std::sin(xb[3]), arm_b);
    internal::UwbRangeKernel(xa.data(), xb.data(), ra, rb, range, 10.0, &r1, ja1, jb1, &cauchy);
    internal::UwbRangeKernel(xa.data(), xb.data(), ra, rb, range, 10.0, &r2, ja2, jb2);
    RobustifyPairPart<1>(cauchy, &r2, ja2, jb2);
    EXPECT_EQ(r1, r2);
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(ja1[c], ja2[c]);
      EXPECT_EQ(jb1[c], jb2[c]);
    }
  }
}

// long_only: a range longer than predicted gets the loss, bit for bit as
// with it on both sides; a shorter one stays the plain square.
TEST(PairStackFactor, LongOnlyLossRobustifiesOnlyLongerRanges) {
  std::mt19937 rng(24);
  std::normal_distribution<double> e(0.0, 3.0);
  const InlineLoss cauchy({LossKind::kCauchy, 2.0});
  int longer = 0, shorter = 0;
  for (int k = 0; k < 200; ++k) {
    const Pose4 a = RandomPose(rng, k), b = RandomPose(rng, k + 1);
    const Vector4 xa = a.ToVector(), xb = b.ToVector();
    const Eigen::Vector3d ra =
        internal::RotateYaw(std::cos(xa[3]), std::sin(xa[3]), Eigen::Vector3d(0.1, 0, 0));
    const Eigen::Vector3d rb =
        internal::RotateYaw(std::cos(xb[3]), std::sin(xb[3]), Eigen::Vector3d(0, 0.1, 0));
    const double error = 0.1 * e(rng);
    const double range = (xa.head<3>() + ra - xb.head<3>() - rb).norm() + error;
    double r1, r2, ja1[4], jb1[4], ja2[4], jb2[4];
    internal::UwbRangeKernel(xa.data(), xb.data(), ra, rb, range, 10.0, &r1, ja1, jb1, &cauchy,
                             /*long_only=*/true);
    const bool is_longer = error > 0;
    internal::UwbRangeKernel(xa.data(), xb.data(), ra, rb, range, 10.0, &r2, ja2, jb2,
                             is_longer ? &cauchy : nullptr);
    (is_longer ? longer : shorter)++;
    EXPECT_EQ(r1, r2);
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(ja1[c], ja2[c]);
      EXPECT_EQ(jb1[c], jb2[c]);
    }
  }
  EXPECT_GT(longer, 50);
  EXPECT_GT(shorter, 50);
  // Its Jacobians, with a long and a short outlier in the stack.
  for (int k = 0; k < 50; ++k) {
    const Pose4 a = RandomPose(rng, k), b = RandomPose(rng, k + 1);
    Case c = MakeCase(rng, a, b);
    c.ranges[2].range_m -= 2.0;  // 20σ short
    const PairStackFactor f(0, c.ranges, c.detections, {LossKind::kCauchy, 2.0},
                            {LossKind::kHuber, 2.0}, /*range_loss_long_only=*/true);
    EXPECT_CORRECT_COST_JACOBIANS(f, std::vector<std::vector<double>>({Block(a), Block(b)}), 1e-6);
  }
}

TEST(PairStackFactor, RejectsEmptyAndInvalid) {
  EXPECT_THROW(PairStackFactor(0, {}, {}, {}, {}), std::invalid_argument);
  RangeObservation r;
  r.j = 1;
  r.sigma_m = 0.0;
  EXPECT_THROW(PairStackFactor(0, {r}, {}, {}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse
