#include "factors/detection_factor.h"

#include <gtest/gtest.h>

#include <random>

#include "factors/factor_test_util.h"
#include "tests/testing/jacobian_check.h"

namespace swarmfuse {
namespace {

using testing::Block;
using testing::EvaluateCost;
using testing::RandomPose;
using testing::RandomVector;

TEST(DetectionFactor, HandComputedResidual) {
  // Observer at (1, 2, 0) facing +y sees the target 3 m ahead, 1 m up.
  const Pose4 pi(1, 2, 0, M_PI / 2), pj(1, 5, 1, -2.0);
  const Eigen::Vector3d offset(0.1, 0, 0);
  const Eigen::Vector3d expected(2.9, 0, 1);
  EXPECT_TRUE(PredictDetection(pi, pj, offset).isApprox(expected, 1e-12));

  const Eigen::Vector3d z(2.5, 0.2, 1.0);
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.04, 0.01, 0.25).asDiagonal();
  const DetectionFactor f(z, cov, offset);
  const auto ev = EvaluateCost(f, {Block(pi), Block(pj)});
  ASSERT_TRUE(ev.ok);
  EXPECT_TRUE(ev.residuals.isApprox(Eigen::Vector3d(0.4 / 0.2, -0.2 / 0.1, 0.0), 1e-12))
      << ev.residuals.transpose();
  EXPECT_TRUE(f.Error(pi, pj).isApprox(expected - z, 1e-12));
  // Moving the target along world −x moves it to the observer's left (+y body).
  EXPECT_NEAR(ev.jacobians[1](1, 0), -1.0 / 0.1, 1e-12);
  EXPECT_EQ(ev.jacobians[1].col(3).cwiseAbs().maxCoeff(), 0.0);
}

TEST(DetectionFactor, ZeroAtGroundTruth) {
  std::mt19937 rng(21);
  for (int k = 0; k < testing::kRandomTrials; ++k) {
    const Pose4 pi = RandomPose(rng, k), pj = RandomPose(rng, k + 1);
    const Eigen::Vector3d o = RandomVector(rng, 0.2);
    const Eigen::Vector3d z = PredictDetection(pi, pj, o);
    // Independent formula: R(ψ_i)ᵀ·(p_j − p_i − R(ψ_i)·o).
    const Eigen::Vector3d z_ref =
        YawRotation(pi.yaw()).transpose() * (pj.p() - pi.p() - YawRotation(pi.yaw()) * o);
    EXPECT_TRUE(z.isApprox(z_ref, 1e-12));
    const DetectionObservation m =
        MakeDetectionObservation(z, DetectionCovariance(z, 0.2, 0.02), o);
    EXPECT_LT(EvaluateCost(DetectionFactor(m), {Block(pi), Block(pj)}).residuals.norm(), 1e-9);
    EXPECT_LT(EvaluateCost(*MakeDetectionAutoDiff(m), {Block(pi), Block(pj)}).residuals.norm(),
              1e-9);
    EXPECT_NEAR(DetectionFactor(m).SquaredMahalanobis(pi, pj), 0.0, 1e-18);
  }
}

TEST(DetectionFactor, JacobiansMatchNumericAndAutodiff) {
  std::mt19937 rng(22);
  for (int k = 0; k < testing::kRandomTrials; ++k) {
    const Pose4 pi = RandomPose(rng, k), pj = RandomPose(rng, k + 1);
    const Eigen::Vector3d o = RandomVector(rng, 0.2);
    const Eigen::Vector3d z = PredictDetection(pi, pj, o) + RandomVector(rng, 0.5);
    const DetectionObservation m =
        MakeDetectionObservation(z, DetectionCovariance(z, 0.3, 0.01), o);
    const DetectionFactor f(m);
    const std::vector<std::vector<double>> x = {Block(pi), Block(pj)};
    ASSERT_GT(EvaluateCost(f, x).residuals.norm(), 1e-6);
    EXPECT_CORRECT_COST_JACOBIANS(f, x, 1e-6);
    EXPECT_COST_FUNCTIONS_AGREE(f, *MakeDetectionAutoDiff(m), x, 1e-12);
  }
}

TEST(DetectionFactor, WhiteningMatchesInverseCovariance) {
  // ‖r‖² = hᵀΣ⁻¹h catches a transposed or lower Cholesky factor.
  std::mt19937 rng(23);
  for (int k = 0; k < 50; ++k) {
    const Pose4 pi = RandomPose(rng, k), pj = RandomPose(rng, k + 1);
    const Eigen::Vector3d z = PredictDetection(pi, pj) + RandomVector(rng, 0.5);
    const Eigen::Matrix3d cov = DetectionCovariance(z, 0.3, 0.02);
    const DetectionFactor f(z, cov);
    const Eigen::Vector3d h = f.Error(pi, pj);
    const double expected = h.dot(cov.inverse() * h);
    EXPECT_NEAR(f.SquaredMahalanobis(pi, pj), expected, 1e-9 * expected);
    EXPECT_NEAR(EvaluateCost(f, {Block(pi), Block(pj)}).residuals.squaredNorm(), expected,
                1e-9 * expected);
    const Eigen::Matrix3d& L = f.sqrt_information();
    EXPECT_EQ(L(1, 0), 0.0);  // upper triangular
    EXPECT_EQ(L(2, 0), 0.0);
    EXPECT_EQ(L(2, 1), 0.0);
    EXPECT_TRUE((L.transpose() * L * cov).isApprox(Eigen::Matrix3d::Identity(), 1e-9));
  }
}

TEST(DetectionFactor, YawPeriodicity) {
  std::mt19937 rng(24);
  for (int k = 0; k < 50; ++k) {
    const Pose4 pi = RandomPose(rng, k), pj = RandomPose(rng, k + 1);
    const Eigen::Vector3d z = PredictDetection(pi, pj) + RandomVector(rng, 0.5);
    const DetectionFactor f(z, DetectionCovariance(z, 0.3, 0.02));
    auto xi = Block(pi);
    const auto a = EvaluateCost(f, {xi, Block(pj)});
    xi[3] += 2 * M_PI;
    const auto b = EvaluateCost(f, {xi, Block(pj)});
    EXPECT_LT(testing::RelativeError(a.residuals, b.residuals), 1e-9);
    EXPECT_LT(testing::RelativeError(a.jacobians[0], b.jacobians[0]), 1e-9);
  }
}

TEST(DetectionCovariance, DepthAlongLineOfSightBearingAcross) {
  const Eigen::Vector3d p(3, -4, 0);  // range 5
  const double sd = 0.4, sb = 0.02;
  const Eigen::Matrix3d cov = DetectionCovariance(p, sd, sb);
  const Eigen::Vector3d u = p.normalized();
  const Eigen::Vector3d v1(0.8, 0.6, 0), v2(0, 0, 1);  // ⊥ u
  EXPECT_TRUE((cov * u).isApprox(sd * sd * u, 1e-12));
  EXPECT_NEAR(v1.dot(cov * v1), std::pow(5 * sb, 2), 1e-14);
  EXPECT_NEAR(v2.dot(cov * v2), std::pow(5 * sb, 2), 1e-14);
  EXPECT_NEAR(v1.dot(cov * v2), 0.0, 1e-14);
  EXPECT_TRUE(cov.isApprox(cov.transpose()));
  // Bearing is undefined at zero range: isotropic depth σ.
  EXPECT_TRUE(DetectionCovariance(Eigen::Vector3d::Zero(), sd, sb)
                  .isApprox(sd * sd * Eigen::Matrix3d::Identity()));
  EXPECT_THROW(DetectionCovariance(p, 0.0, sb), std::invalid_argument);
  EXPECT_THROW(DetectionCovariance(p, sd, -1.0), std::invalid_argument);
  EXPECT_THROW(DetectionCovariance(Eigen::Vector3d(NAN, 0, 0), sd, sb), std::invalid_argument);
}

TEST(DetectionCovariance, DepthSigmaGrowsWithRange) {
  DetectionNoiseOptions o;
  o.depth_sigma_base_m = 0.05;
  o.depth_sigma_per_m2 = 0.01;
  o.bearing_sigma_rad = 0.01;
  EXPECT_DOUBLE_EQ(DetectionDepthSigma(0.0, o), 0.05);
  EXPECT_DOUBLE_EQ(DetectionDepthSigma(5.0, o), 0.05 + 0.25);
  const Eigen::Vector3d p(0, 0, 5);
  EXPECT_NEAR(p.normalized().dot(DetectionCovariance(p, o) * p.normalized()), 0.09, 1e-14);
  EXPECT_NEAR(DetectionCovariance(p, o)(0, 0), std::pow(5 * 0.01, 2), 1e-14);
  o.depth_sigma_per_m2 = -1;
  EXPECT_THROW(DetectionCovariance(p, o), std::invalid_argument);
}

TEST(DetectionFactor, RejectsBadCovariance) {
  const Eigen::Vector3d z(1, 0, 0);
  EXPECT_THROW(DetectionFactor(z, Eigen::Vector3d(1, -1, 1).asDiagonal()), std::invalid_argument);
  EXPECT_THROW(DetectionFactor(z, Eigen::Matrix3d::Zero()), std::invalid_argument);
  Eigen::Matrix3d asym = Eigen::Matrix3d::Identity();
  asym(0, 1) = 0.5;
  EXPECT_THROW(DetectionFactor(z, asym), std::invalid_argument);
  EXPECT_THROW(DetectionFactor(Eigen::Vector3d(NAN, 0, 0), Eigen::Matrix3d::Identity()),
               std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse
