// The factors inside a real Ceres problem: a drone located by UWB ranges to
// three fixed drones plus a detection and a VIO edge converges to the truth,
// with the analytic and autodiff forms landing on the same answer.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <array>

#include "factors/factors.h"

namespace swarmfuse {
namespace {

Vector4 Solve(JacobianMode mode, const LossOptions& loss_options) {
  const std::array<Pose4, 3> anchors = {Pose4(0, 0, 1, 0.0), Pose4(6, 0, 1.5, 2.0),
                                        Pose4(0, 5, 0.5, -2.5)};
  const Pose4 truth_a(3, 2, 1.2, 3.0), truth_b(3.8, 2.4, 1.1, -3.0);  // b across the yaw cut
  const Eigen::Vector3d antenna(0.1, -0.05, 0.02);

  std::array<Vector4, 3> anchor_blocks;
  Vector4 xa = Pose4(1, 1, 0, 2.0).ToVector(), xb = Pose4(4, 4, 2, 2.5).ToVector();
  ceres::Problem problem;
  for (int k = 0; k < 3; ++k) {
    anchor_blocks[k] = anchors[k].ToVector();
    for (auto [x, truth] : {std::pair{&xa, truth_a}, std::pair{&xb, truth_b}}) {
      RangeObservation m;
      m.range_m = UwbPredictedRange(truth, anchors[k], antenna, antenna);
      m.sigma_m = 0.1;
      m.arm_i = m.arm_j = antenna;
      problem.AddResidualBlock(MakeUwbRangeCost(m, mode).release(),
                               MakeLoss(loss_options).release(), x->data(),
                               anchor_blocks[k].data());
    }
    problem.SetParameterBlockConstant(anchor_blocks[k].data());
  }
  const Eigen::Vector3d z = PredictDetection(anchors[0], truth_a);
  problem.AddResidualBlock(
      MakeDetectionCost(MakeDetectionObservation(z, DetectionCovariance(z, 0.3, 0.02)), mode)
          .release(),
      nullptr, anchor_blocks[0].data(), xa.data());
  problem.AddResidualBlock(
      MakeVioMotionCost(VioMotionObservation{Between(truth_a, truth_b),
                                             VioMotionSqrtInformation(0.9, VioNoiseOptions())},
                        mode)
          .release(),
      nullptr, xa.data(), xb.data());
  ceres::Solver::Options options;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  EXPECT_LT(Pose4::FromVector(xa).Boxminus(truth_a).norm(), 1e-6) << xa.transpose();
  EXPECT_LT(Pose4::FromVector(xb).Boxminus(truth_b).norm(), 1e-6) << xb.transpose();
  return xa;
}

TEST(FactorsSolve, RecoversTruthAnalyticAndAutodiff) {
  const Vector4 analytic = Solve(JacobianMode::kAnalytic, {LossKind::kNone, 1.0});
  const Vector4 autodiff = Solve(JacobianMode::kAutoDiff, {LossKind::kNone, 1.0});
  EXPECT_LT((analytic - autodiff).norm(), 1e-6);
  Solve(JacobianMode::kAnalytic, {LossKind::kHuber, 1.345});
}

}  // namespace
}  // namespace swarmfuse
