#include "factors/vio_motion_factor.h"

#include <gtest/gtest.h>

#include <random>

#include "factors/factor_test_util.h"
#include "tests/testing/jacobian_check.h"

namespace swarmfuse {
namespace {

using testing::Block;
using testing::EvaluateCost;
using testing::RandomPose;
using testing::RandomSqrtInformation;
using testing::RandomVector;

TEST(VioMotionFactor, HandComputedResidual) {
  // Keyframe a faces +y; b is 2 m ahead and yawed by 0.1 more. VIO says
  // "1.5 m ahead, 0.5 m left, yaw +0.3".
  const Pose4 pa(1, 1, 0, M_PI / 2), pb(1, 3, 0, M_PI / 2 + 0.1);
  const Pose4 z(1.5, 0.5, 0, 0.3);
  const Vector4 sig(0.1, 0.1, 0.2, 0.05);
  const VioMotionFactor f(z, sig.cwiseInverse().asDiagonal());
  // e_p = R(0.3)ᵀ·((2, 0, 0) − (1.5, 0.5, 0)), e_ψ = 0.1 − 0.3.
  const Eigen::Vector3d ep = YawRotation(0.3).transpose() * Eigen::Vector3d(0.5, -0.5, 0);
  const Vector4 expected(ep.x() / 0.1, ep.y() / 0.1, 0.0, -0.2 / 0.05);
  const auto ev = EvaluateCost(f, {Block(pa), Block(pb)});
  EXPECT_LT((ev.residuals - expected).norm(), 1e-12) << ev.residuals.transpose();
}

TEST(VioMotionFactor, ErrorMatchesPoseAlgebra) {
  // With L = I the residual is ⊟(z⁻¹·a⁻¹·b), computed here via core/pose4.
  std::mt19937 rng(31);
  for (int k = 0; k < testing::kRandomTrials; ++k) {
    const Pose4 pa = RandomPose(rng, k), pb = RandomPose(rng, k + 1), z = RandomPose(rng, k + 2);
    const Vector4 expected = (z.Inverse() * (pa.Inverse() * pb)).ToVector();
    const VioMotionFactor f(z, Matrix4::Identity());
    const auto ev = EvaluateCost(f, {Block(pa), Block(pb)});
    Vector4 d = ev.residuals - expected;
    d[3] = WrapAngle(d[3]);  // ±π are the same angle
    EXPECT_LT(d.norm(), 1e-9);
    EXPECT_GT(ev.residuals[3], -M_PI);
    EXPECT_LE(ev.residuals[3], M_PI);
    Vector4 de = f.Error(pa, pb) - expected;
    de[3] = WrapAngle(de[3]);
    EXPECT_LT(de.norm(), 1e-9);
  }
}

TEST(VioMotionFactor, ZeroAtGroundTruth) {
  std::mt19937 rng(32);
  for (int k = 0; k < testing::kRandomTrials; ++k) {
    const Pose4 pa = RandomPose(rng, k), pb = RandomPose(rng, k + 1);
    const VioMotionObservation m{Between(pa, pb), RandomSqrtInformation(rng)};
    EXPECT_LT(EvaluateCost(VioMotionFactor(m), {Block(pa), Block(pb)}).residuals.norm(), 1e-9);
    EXPECT_LT(EvaluateCost(*MakeVioMotionAutoDiff(m), {Block(pa), Block(pb)}).residuals.norm(),
              1e-9);
  }
}

TEST(VioMotionFactor, JacobiansMatchNumericAndAutodiff) {
  std::mt19937 rng(33);
  std::uniform_real_distribution<double> dyaw(-0.5, 0.5);
  for (int k = 0; k < testing::kRandomTrials; ++k) {
    const Pose4 pa = RandomPose(rng, k), pb = RandomPose(rng, k + 1);
    const Vector4 noise(0.3 * dyaw(rng), 0.3 * dyaw(rng), 0.3 * dyaw(rng), dyaw(rng));
    const VioMotionObservation m{Between(pa, pb).Boxplus(noise), RandomSqrtInformation(rng)};
    const VioMotionFactor f(m);
    const std::vector<std::vector<double>> x = {Block(pa), Block(pb)};
    ASSERT_GT(EvaluateCost(f, x).residuals.norm(), 1e-6);
    EXPECT_CORRECT_COST_JACOBIANS(f, x, 1e-6);
    EXPECT_COST_FUNCTIONS_AGREE(f, *MakeVioMotionAutoDiff(m), x, 1e-12);
  }
}

TEST(VioMotionFactor, YawWrapAroundPi) {
  // a at 3.1 rad, b at −3.1 rad (= 3.1832): a 0.0832 rad turn across the cut.
  const Matrix4 L = Vector4(10, 10, 10, 100).asDiagonal();
  const double turn = 2 * M_PI - 6.2;
  const VioMotionFactor f(Pose4(1, 0, 0, turn + 0.01), L);
  const Pose4 pa(0, 0, 0, 3.1);
  const Pose4 pb = pa * Pose4(1, 0, 0, turn);
  ASSERT_LT(pb.yaw(), 0.0);  // stored wrapped, on the far side of the cut
  const auto across = EvaluateCost(f, {Block(pa), Block(pb)});
  // Same motion away from the cut.
  const Pose4 qa(0, 0, 0, 0.2), qb = qa * Pose4(1, 0, 0, turn);
  const auto plain = EvaluateCost(f, {Block(qa), Block(qb)});
  EXPECT_NEAR(across.residuals[3], -0.01 * 100, 1e-9);
  EXPECT_LT((across.residuals - plain.residuals).norm(), 1e-9);
  EXPECT_CORRECT_COST_JACOBIANS(f, (std::vector<std::vector<double>>{Block(pa), Block(pb)}), 1e-6);
  // A measured yaw on the other side of the cut from the estimate.
  const VioMotionFactor g(Pose4(0, 0, 0, M_PI - 0.01), L);
  const auto ev = EvaluateCost(g, {{0, 0, 0, 0}, {0, 0, 0, -M_PI + 0.01}});
  EXPECT_NEAR(ev.residuals[3], 0.02 * 100, 1e-9);
}

TEST(VioNoise, VarianceGrowsWithDistance) {
  VioNoiseOptions o;
  o.c_p = 0.01;
  o.c_psi = 1e-4;
  o.min_pos_sigma_m = 0.001;
  o.min_yaw_sigma_rad = 0.0001;
  const Vector4 s = VioMotionSigmas(4.0, o);
  EXPECT_NEAR(s[0], std::sqrt(0.01 * 4 + 0.5 * 1e-4 * 16), 1e-15);
  EXPECT_EQ(s[0], s[1]);
  EXPECT_EQ(s[0], s[2]);
  EXPECT_NEAR(s[3], std::sqrt(1e-4 * 4), 1e-15);
  EXPECT_TRUE(VioMotionSqrtInformation(4.0, o).isApprox(Matrix4(s.cwiseInverse().asDiagonal())));
  EXPECT_GT(VioMotionSigmas(8.0, o)[0], s[0]);
  EXPECT_GT(VioMotionSigmas(8.0, o)[3], s[3]);
}

TEST(VioNoise, HoverUsesFloors) {
  const VioNoiseOptions o;
  const Vector4 s = VioMotionSigmas(0.0, o);
  EXPECT_EQ(s[0], o.min_pos_sigma_m);
  EXPECT_EQ(s[3], o.min_yaw_sigma_rad);
  const Matrix4 L = VioMotionSqrtInformation(0.0, o);
  ASSERT_TRUE(L.allFinite());
  const Pose4 p(1, 2, 3, 0.5);
  const VioMotionFactor f(Pose4(), L);
  const auto ev = EvaluateCost(f, {Block(p), Block(p.Boxplus(Vector4(0.001, 0, 0, 0.001)))});
  EXPECT_TRUE(ev.residuals.allFinite());
  EXPECT_TRUE(ev.jacobians[0].allFinite() && ev.jacobians[1].allFinite());
  EXPECT_GT(ev.residuals.norm(), 0.0);
}

TEST(VioNoise, DefaultsMatchDocumentedDrift) {
  // 100 keyframes of 0.5 m: accumulated σ_p ≈ 1% of 50 m.
  const VioNoiseOptions o;
  const double var_p = 100 * std::pow(VioMotionSigmas(0.5, o)[0], 2);
  EXPECT_GT(std::sqrt(var_p) / 50.0, 0.009);
  EXPECT_LT(std::sqrt(var_p) / 50.0, 0.011);
  // One minute at 1 m/s in 1 m keyframes: σ_ψ within 0.5–1°.
  const double var_y = 60 * std::pow(VioMotionSigmas(1.0, o)[3], 2);
  EXPECT_GT(std::sqrt(var_y) * 180 / M_PI, 0.5);
  EXPECT_LT(std::sqrt(var_y) * 180 / M_PI, 1.0);
}

TEST(VioNoise, RejectsBadInput) {
  const VioNoiseOptions o;
  EXPECT_THROW(VioMotionSigmas(-1.0, o), std::invalid_argument);
  EXPECT_THROW(VioMotionSigmas(NAN, o), std::invalid_argument);
  VioNoiseOptions bad = o;
  bad.min_pos_sigma_m = 0.0;
  EXPECT_THROW(VioMotionSigmas(1.0, bad), std::invalid_argument);
  bad = o;
  bad.c_psi = -1e-6;
  try {
    VioMotionSigmas(1.0, bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("c_psi"), std::string::npos) << e.what();
  }
  Matrix4 L = Matrix4::Identity();
  L(2, 2) = NAN;
  EXPECT_THROW(VioMotionFactor(Pose4(), L), std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse
