#include "factors/uwb_range_factor.h"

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

RangeObservation Measurement(double range, double sigma, const Eigen::Vector3d& ai,
                             const Eigen::Vector3d& aj, double bias = 0.0) {
  RangeObservation m;
  m.range_m = range;
  m.sigma_m = sigma;
  m.bias_m = bias;
  m.arm_i = ai;
  m.arm_j = aj;
  return m;
}

// p + R(ψ)·a written out independently of the factor's code.
Eigen::Vector3d AntennaInWorld(const Pose4& pose, const Eigen::Vector3d& a) {
  return pose.p() + YawRotation(pose.yaw()) * a;
}

TEST(UwbRangeFactor, HandComputedResidual) {
  // Antenna (1, 0, 0) on a body yawed by +90° sits at (0, 1, 0): 3 m from j.
  const Pose4 pi(0, 0, 0, M_PI / 2), pj(3, 1, 0, 0.7);
  const UwbRangeFactor f(Measurement(2.5, 0.1, {1, 0, 0}, {0, 0, 0}, 0.2));
  const auto ev = EvaluateCost(f, {Block(pi), Block(pj)});
  ASSERT_TRUE(ev.ok);
  EXPECT_NEAR(ev.residuals[0], (3.0 - (2.5 - 0.2)) / 0.1, 1e-12);
  EXPECT_NEAR(f.PredictedRange(pi, pj), 3.0, 1e-12);
  EXPECT_NEAR(f.Error(pi, pj), 0.7, 1e-12);
  // u = (−1, 0, 0): moving i along −x lengthens the range.
  EXPECT_NEAR(ev.jacobians[0](0, 0), -10.0, 1e-12);
  EXPECT_NEAR(ev.jacobians[1](0, 0), 10.0, 1e-12);
  // Yawing i rotates its antenna from (0,1,0) towards (−1,0,0): away from j.
  EXPECT_NEAR(ev.jacobians[0](0, 3), 10.0, 1e-12);
  EXPECT_NEAR(ev.jacobians[1](0, 3), 0.0, 1e-12);
}

TEST(UwbRangeFactor, ZeroAtGroundTruth) {
  std::mt19937 rng(11);
  for (int k = 0; k < testing::kRandomTrials; ++k) {
    const Pose4 pi = RandomPose(rng, k), pj = RandomPose(rng, k + 1);
    const Eigen::Vector3d ai = RandomVector(rng, 0.3), aj = RandomVector(rng, 0.3);
    const double bias = 0.1 * (k % 3);
    const double truth = (AntennaInWorld(pi, ai) - AntennaInWorld(pj, aj)).norm();
    const auto m = Measurement(truth + bias, 0.05, ai, aj, bias);
    const UwbRangeFactor f(m);
    EXPECT_NEAR(f.PredictedRange(pi, pj), truth, 1e-12);
    EXPECT_NEAR(UwbPredictedRange(pi, pj, ai, aj), truth, 1e-12);
    EXPECT_NEAR(EvaluateCost(f, {Block(pi), Block(pj)}).residuals[0], 0.0, 1e-10);
    EXPECT_NEAR(EvaluateCost(*MakeUwbRangeAutoDiff(m), {Block(pi), Block(pj)}).residuals[0], 0.0,
                1e-10);
  }
}

TEST(UwbRangeFactor, JacobiansMatchNumericAndAutodiff) {
  std::mt19937 rng(12);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int k = 0; k < testing::kRandomTrials; ++k) {
    const Pose4 pi = RandomPose(rng, k), pj = RandomPose(rng, k + 1);
    const Eigen::Vector3d ai = RandomVector(rng, 0.3), aj = RandomVector(rng, 0.3);
    const double range = UwbPredictedRange(pi, pj, ai, aj) + noise(rng);
    const auto m = Measurement(range, 0.1, ai, aj, 0.05);
    const UwbRangeFactor f(m);
    const std::vector<std::vector<double>> x = {Block(pi), Block(pj)};
    ASSERT_GT(std::abs(EvaluateCost(f, x).residuals[0]), 1e-6);  // non-zero error
    EXPECT_CORRECT_COST_JACOBIANS(f, x, 1e-6);
    EXPECT_COST_FUNCTIONS_AGREE(f, *MakeUwbRangeAutoDiff(m), x, 1e-12);
  }
}

TEST(UwbRangeFactor, CoincidentAntennasStayFinite) {
  // Antenna of i at (1, 0, 0) lands exactly on j's origin.
  const auto m = Measurement(2.0, 0.1, {1, 0, 0}, {0, 0, 0});
  const std::vector<std::vector<double>> x = {{0, 0, 0, 0}, {1, 0, 0, 0.3}};
  for (JacobianMode mode : {JacobianMode::kAnalytic, JacobianMode::kAutoDiff}) {
    const auto f = MakeUwbRangeCost(m, mode);
    const auto ev = EvaluateCost(*f, x);
    ASSERT_TRUE(ev.ok);
    EXPECT_DOUBLE_EQ(ev.residuals[0], -20.0);
    for (const auto& J : ev.jacobians) {
      ASSERT_TRUE(J.allFinite());
      EXPECT_EQ(J.cwiseAbs().maxCoeff(), 0.0);  // the documented zero subgradient
    }
  }
  // Coincident bodies without lever arms.
  const auto ev = EvaluateCost(UwbRangeFactor(Measurement(1.0, 0.1, {0, 0, 0}, {0, 0, 0})),
                               {{1, 2, 3, 0}, {1, 2, 3, 2}});
  EXPECT_TRUE(ev.residuals.allFinite());
  EXPECT_TRUE(ev.jacobians[0].allFinite() && ev.jacobians[1].allFinite());
}

TEST(UwbRangeFactor, YawPeriodicity) {
  // A yaw block that Ceres has pushed past π must give the same residual and
  // Jacobians as its wrapped value.
  std::mt19937 rng(13);
  for (int k = 0; k < 50; ++k) {
    const Pose4 pi = RandomPose(rng, k), pj = RandomPose(rng, k + 1);
    const UwbRangeFactor f(Measurement(3.0, 0.1, RandomVector(rng, 0.3), RandomVector(rng, 0.3)));
    auto xi = Block(pi), xj = Block(pj);
    const auto a = EvaluateCost(f, {xi, xj});
    xi[3] += 2 * M_PI;
    xj[3] -= 2 * M_PI;
    const auto b = EvaluateCost(f, {xi, xj});
    EXPECT_NEAR(a.residuals[0], b.residuals[0], 1e-9);
    EXPECT_LT(testing::RelativeError(a.jacobians[0], b.jacobians[0]), 1e-9);
    EXPECT_LT(testing::RelativeError(a.jacobians[1], b.jacobians[1]), 1e-9);
  }
}

TEST(UwbRangeFactor, NullJacobianBlockIsSkipped) {
  const UwbRangeFactor f(Measurement(2.0, 0.1, {0.1, 0, 0}, {0, 0.2, 0}));
  std::vector<double> xi = {0, 0, 0, 0.1}, xj = {1, 2, 0, -0.4};
  const double* params[] = {xi.data(), xj.data()};
  double r = 0, Jj[4] = {0, 0, 0, 0};
  double* jac[] = {nullptr, Jj};
  ASSERT_TRUE(f.Evaluate(params, &r, jac));
  const auto full = EvaluateCost(f, {xi, xj});
  for (int c = 0; c < 4; ++c) EXPECT_DOUBLE_EQ(Jj[c], full.jacobians[1](0, c));
}

TEST(UwbRangeFactor, RejectsBadMeasurement) {
  EXPECT_THROW(UwbRangeFactor(Measurement(1.0, 0.0, {0, 0, 0}, {0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(UwbRangeFactor(Measurement(1.0, -1.0, {0, 0, 0}, {0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(UwbRangeFactor(Measurement(NAN, 0.1, {0, 0, 0}, {0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(UwbRangeResidual(Measurement(1.0, 0.1, {NAN, 0, 0}, {0, 0, 0})),
               std::invalid_argument);
  try {
    UwbRangeFactor f(Measurement(1.0, 0.0, {0, 0, 0}, {0, 0, 0}));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sigma_m"), std::string::npos) << e.what();
  }
}

TEST(UwbRangeFactor, FactoryHonoursMode) {
  const auto m = Measurement(1.0, 0.1, {0, 0, 0}, {0, 0, 0});
  EXPECT_NE(dynamic_cast<UwbRangeFactor*>(MakeUwbRangeCost(m).get()), nullptr);
  EXPECT_EQ(dynamic_cast<UwbRangeFactor*>(MakeUwbRangeCost(m, JacobianMode::kAutoDiff).get()),
            nullptr);
}

}  // namespace
}  // namespace swarmfuse
