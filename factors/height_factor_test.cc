#include "factors/height_factor.h"

#include <gtest/gtest.h>

#include <random>

#include "factors/factor_test_util.h"
#include "factors/loss.h"
#include "tests/testing/jacobian_check.h"

namespace swarmfuse {
namespace {

using testing::Block;
using testing::EvaluateCost;
using testing::RandomPose;

HeightObservation Measurement(double height, double floor, double sigma) {
  HeightObservation m;
  m.height_m = height;
  m.floor_m = floor;
  m.sigma_m = sigma;
  return m;
}

TEST(HeightFactor, HandComputedResidual) {
  // z = 1.5 over a floor at −0.25, read as 1.6: 0.15 m too low.
  const HeightFactor f(Measurement(1.6, -0.25, 0.05));
  const auto ev = EvaluateCost(f, {{3.0, -2.0, 1.5, 0.7}});
  ASSERT_TRUE(ev.ok);
  EXPECT_NEAR(ev.residuals[0], (1.5 + 0.25 - 1.6) / 0.05, 1e-12);
  EXPECT_NEAR(f.Error(1.5), 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(ev.jacobians[0](0, 2), 20.0);
  EXPECT_EQ(ev.jacobians[0](0, 0), 0.0);
  EXPECT_EQ(ev.jacobians[0](0, 3), 0.0);
}

TEST(HeightFactor, JacobiansMatchNumericAndAutodiff) {
  std::mt19937 rng(31);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int k = 0; k < testing::kRandomTrials; ++k) {
    const Pose4 p = RandomPose(rng, k);
    const auto m = Measurement(std::abs(p.p().z()) + 0.5 + noise(rng), noise(rng), 0.05);
    const HeightFactor f(m);
    const std::vector<std::vector<double>> x = {Block(p)};
    EXPECT_NEAR(EvaluateCost(f, x).residuals[0], (p.p().z() - m.floor_m - m.height_m) / 0.05, 1e-9);
    EXPECT_CORRECT_COST_JACOBIANS(f, x, 1e-6);
    EXPECT_COST_FUNCTIONS_AGREE(f, *MakeHeightAutoDiff(m), x, 1e-12);
  }
}

TEST(HeightFactor, RobustLossBoundsAnObstacleHit) {
  // An obstacle 0.8 m tall under the drone reads 0.8 m short: with Cauchy at
  // 2σ its weight, 1/(1 + r²/2²) at r = 16.4, is under 2% of a floor reading's.
  const auto loss = MakeLoss({LossKind::kCauchy, 2.0});
  const HeightFactor on_floor(Measurement(1.5, 0.0, 0.05));
  const HeightFactor on_box(Measurement(0.7, 0.0, 0.05));
  const std::vector<std::vector<double>> x = {{0, 0, 1.52, 0}};
  double rho_floor[3], rho_box[3];
  const double r_floor = EvaluateCost(on_floor, x).residuals[0];
  const double r_box = EvaluateCost(on_box, x).residuals[0];
  loss->Evaluate(r_floor * r_floor, rho_floor);
  loss->Evaluate(r_box * r_box, rho_box);
  EXPECT_NEAR(rho_box[1], 1.0 / (1.0 + r_box * r_box / 4.0), 1e-12);
  EXPECT_LT(rho_box[1], 0.02 * rho_floor[1]);
}

TEST(HeightFactor, RejectsBadMeasurement) {
  EXPECT_THROW(HeightFactor(Measurement(1.0, 0.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(HeightFactor(Measurement(1.0, 0.0, -1.0)), std::invalid_argument);
  EXPECT_THROW(HeightFactor(Measurement(NAN, 0.0, 0.1)), std::invalid_argument);
  EXPECT_THROW(HeightFactor(Measurement(1.0, INFINITY, 0.1)), std::invalid_argument);
  EXPECT_THROW(HeightResidual(Measurement(1.0, 0.0, NAN)), std::invalid_argument);
  try {
    HeightFactor f(Measurement(1.0, 0.0, 0.0));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sigma_m"), std::string::npos) << e.what();
  }
}

TEST(HeightFactor, FactoryHonoursMode) {
  const auto m = Measurement(1.0, 0.0, 0.1);
  EXPECT_NE(dynamic_cast<HeightFactor*>(MakeHeightCost(m).get()), nullptr);
  EXPECT_EQ(dynamic_cast<HeightFactor*>(MakeHeightCost(m, JacobianMode::kAutoDiff).get()), nullptr);
}

}  // namespace
}  // namespace swarmfuse
