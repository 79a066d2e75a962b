#include "factors/stacked_factor.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>

#include "factors/detection_factor.h"
#include "factors/factor_test_util.h"
#include "factors/loss.h"
#include "factors/uwb_range_factor.h"
#include "tests/testing/jacobian_check.h"

namespace swarmfuse {
namespace {

using testing::Block;
using testing::RandomPose;
using testing::RandomVector;

struct Parts {
  std::vector<StackedFactor::Part> parts;
  // The same measurements as Ceres would hold them one block each.
  struct Separate {
    const ceres::CostFunction* cost;
    const ceres::LossFunction* loss;
    bool reversed;
  };
  std::vector<Separate> blocks;
};

// Three ranges and two detections between two poses, some of them outliers,
// with a Cauchy loss on the ranges and Huber on the detections.
Parts MakeParts(std::mt19937& rng, const Pose4& a, const Pose4& b, JacobianMode mode,
                int ranges = 3, double arm = 0.2) {
  Parts out;
  std::normal_distribution<double> n(0.0, 1.0);
  std::shared_ptr<const ceres::LossFunction> cauchy = MakeLoss({LossKind::kCauchy, 2.0});
  std::shared_ptr<const ceres::LossFunction> huber = MakeLoss({LossKind::kHuber, 2.0});
  for (int i = 0; i < ranges; ++i) {
    RangeObservation m;
    m.arm_i = RandomVector(rng, arm);
    m.arm_j = RandomVector(rng, arm);
    m.sigma_m = 0.1;
    // The third is a 3 m outlier: deep in the Cauchy's flat part.
    m.range_m = UwbPredictedRange(a, b, m.arm_i, m.arm_j) + 0.1 * n(rng) + (i == 2 ? 3 : 0);
    out.parts.push_back({std::shared_ptr<const ceres::CostFunction>(MakeUwbRangeCost(m, mode)),
                         i == 1 ? nullptr : cauchy});
  }
  for (int i = 0; i < 2; ++i) {
    // The second is b's detection of a: its cost takes (b, a).
    const bool reversed = i == 1;
    const Eigen::Vector3d z = (reversed ? PredictDetection(b, a) : PredictDetection(a, b)) +
                              0.05 * RandomVector(rng, 1.0) +
                              (i == 1 ? RandomVector(rng, 1.5) : Eigen::Vector3d::Zero());
    DetectionObservation dm =
        MakeDetectionObservation(z, 0.01 * Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    out.parts.push_back(
        {std::shared_ptr<const ceres::CostFunction>(MakeDetectionCost(dm, mode)), huber, reversed});
  }
  for (const auto& p : out.parts) out.blocks.push_back({p.cost.get(), p.loss.get(), p.reversed});
  return out;
}

void AddSeparate(const Parts& parts, ceres::Problem* problem, double* xa, double* xb) {
  for (const auto& b : parts.blocks) {
    problem->AddResidualBlock(const_cast<ceres::CostFunction*>(b.cost),
                              const_cast<ceres::LossFunction*>(b.loss), b.reversed ? xb : xa,
                              b.reversed ? xa : xb);
  }
}

// Cost and gradient of the measurements as separate Ceres blocks, each with
// its own loss: what the stacked factor must reproduce.
void SeparateCostAndGradient(const Parts& parts, std::vector<double> xa, std::vector<double> xb,
                             double* cost, std::vector<double>* gradient) {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  AddSeparate(parts, &problem, xa.data(), xb.data());
  problem.Evaluate(ceres::Problem::EvaluateOptions(), cost, nullptr, gradient, nullptr);
}

void StackedCostAndGradient(const StackedFactor& f, std::vector<double> xa, std::vector<double> xb,
                            double* cost, std::vector<double>* gradient) {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  problem.AddResidualBlock(const_cast<StackedFactor*>(&f), nullptr, xa.data(), xb.data());
  problem.Evaluate(ceres::Problem::EvaluateOptions(), cost, nullptr, gradient, nullptr);
}

TEST(StackedFactor, SameCostAndGradientAsSeparateRobustBlocks) {
  std::mt19937 rng(5);
  for (int k = 0; k < 100; ++k) {
    const Pose4 a = RandomPose(rng, k), b = RandomPose(rng, k + 1);
    const Parts parts = MakeParts(rng, a, b, JacobianMode::kAnalytic);
    const StackedFactor f(parts.parts);
    ASSERT_EQ(f.num_residuals(), 3 + 2 * 3);
    // Away from the measurements' own optimum, so the gradient is not ~0.
    auto xa = Block(a), xb = Block(b);
    xa[0] += 0.3;
    xb[3] -= 0.2;
    double c_sep, c_stk;
    std::vector<double> g_sep, g_stk;
    SeparateCostAndGradient(parts, xa, xb, &c_sep, &g_sep);
    StackedCostAndGradient(f, xa, xb, &c_stk, &g_stk);
    EXPECT_NEAR(c_stk, c_sep, 1e-9 * std::max(1.0, c_sep));
    ASSERT_EQ(g_stk.size(), g_sep.size());
    for (size_t i = 0; i < g_sep.size(); ++i) {
      EXPECT_NEAR(g_stk[i], g_sep[i], 1e-7 * std::max(1.0, std::abs(g_sep[i]))) << i;
    }
  }
}

TEST(StackedFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(6);
  for (int k = 0; k < 100; ++k) {
    const Pose4 a = RandomPose(rng, k), b = RandomPose(rng, k + 1);
    for (JacobianMode mode : {JacobianMode::kAnalytic, JacobianMode::kAutoDiff}) {
      const StackedFactor f(MakeParts(rng, a, b, mode).parts);
      auto xa = Block(a), xb = Block(b);
      xa[1] -= 0.2;
      EXPECT_CORRECT_COST_JACOBIANS(f, std::vector<std::vector<double>>({xa, xb}), 1e-6);
    }
  }
}

TEST(StackedFactor, WithoutLossesIsThePlainStack) {
  std::mt19937 rng(7);
  const Pose4 a = RandomPose(rng), b = RandomPose(rng);
  Parts parts = MakeParts(rng, a, b, JacobianMode::kAnalytic);
  for (auto& p : parts.parts) p.loss.reset();
  const StackedFactor f(parts.parts);
  const std::vector<std::vector<double>> x = {Block(a), Block(b)};
  const auto stacked = testing::EvaluateCost(f, x);
  for (size_t i = 0; i < parts.parts.size(); ++i) {
    const bool rev = parts.parts[i].reversed;
    const auto one = testing::EvaluateCost(*parts.parts[i].cost,
                                           rev ? std::vector<std::vector<double>>{x[1], x[0]} : x);
    const int r0 = f.row_offset(i), m = parts.parts[i].cost->num_residuals();
    EXPECT_EQ(stacked.residuals.segment(r0, m), one.residuals);
    EXPECT_EQ(stacked.jacobians[0].middleRows(r0, m), one.jacobians[rev ? 1 : 0]);
    EXPECT_EQ(stacked.jacobians[1].middleRows(r0, m), one.jacobians[rev ? 0 : 1]);
  }
}

TEST(StackedFactor, SolvesToTheSameMinimumAsSeparateBlocks) {
  std::mt19937 rng(8);
  for (int k = 0; k < 20; ++k) {
    const Pose4 a = RandomPose(rng, 1), b = RandomPose(rng, 2);
    // Enough ranges with long lever arms that b's yaw is well determined.
    const Parts parts = MakeParts(rng, a, b, JacobianMode::kAnalytic, 12, 0.8);
    const StackedFactor f(parts.parts);
    auto solve = [&](bool stacked) {
      auto xa = Block(a), xb = Block(b);
      xb[0] += 0.2;
      xb[3] += 0.1;
      ceres::Problem::Options po;
      po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      ceres::Problem problem(po);
      if (stacked) {
        problem.AddResidualBlock(const_cast<StackedFactor*>(&f), nullptr, xa.data(), xb.data());
      } else {
        AddSeparate(parts, &problem, xa.data(), xb.data());
      }
      problem.SetParameterBlockConstant(xa.data());
      ceres::Solver::Options so;
      so.max_num_iterations = 200;
      so.function_tolerance = 1e-14;
      so.gradient_tolerance = 1e-14;
      so.parameter_tolerance = 1e-14;
      ceres::Solver::Summary s;
      ceres::Solve(so, &problem, &s);
      return xb;
    };
    const auto sep = solve(false), stk = solve(true);
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(stk[i], sep[i], 1e-6) << "trial " << k << " coord " << i;
  }
}

TEST(StackedFactor, TinyResidualsStayFinite) {
  // Cauchy's ρ(s) = c²·log(1 + s/c²) rounds to 0 for tiny s: w = √(ρ/s)
  // would be 0 and w' infinite.
  std::shared_ptr<const ceres::LossFunction> cauchy = MakeLoss({LossKind::kCauchy, 2.0});
  for (double r0 : {0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3}) {
    for (int m : {1, 3}) {
      std::vector<double> r(m, r0), ja(4 * m, 0.7), jb(4 * m, -0.3);
      double* jac[2] = {ja.data(), jb.data()};
      RobustifyPart(*cauchy, m, {4, 4}, r.data(), jac);
      for (double v : r) EXPECT_TRUE(std::isfinite(v)) << r0;
      for (double v : ja) EXPECT_TRUE(std::isfinite(v)) << r0;
      for (double v : jb) EXPECT_TRUE(std::isfinite(v)) << r0;
      // Near zero the robustified residual is the residual.
      EXPECT_NEAR(r[0], r0, 1e-6 * std::max(r0, 1e-30) + 1e-15);
    }
  }
}

// A one-block cost cannot be stacked with a two-block range.
struct OneBlockCost final : public ceres::SizedCostFunction<1, 4> {
  bool Evaluate(double const* const* x, double* r, double** /*jacobians*/) const override {
    r[0] = x[0][0];
    return true;
  }
};

TEST(StackedFactor, RejectsMismatchedParts) {
  RangeObservation m;
  m.range_m = 1.0;
  std::vector<StackedFactor::Part> parts;
  EXPECT_THROW(StackedFactor{parts}, std::invalid_argument);
  parts.push_back({std::shared_ptr<const ceres::CostFunction>(MakeUwbRangeCost(m)), nullptr});
  parts.push_back({std::make_shared<OneBlockCost>(), nullptr});
  EXPECT_THROW(StackedFactor{parts}, std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse
