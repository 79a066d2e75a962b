#include "marginalization/linearize.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "factors/pose_prior_factor.h"
#include "factors/uwb_range_factor.h"
#include "factors/vio_motion_factor.h"

namespace swarmfuse::marginalization {
namespace {

// ρ(s) = s + c·s²: ρ'' > 0, so Ceres takes the second-order (α ≠ 0) branch,
// which none of its stock losses do in their robust region.
class ConvexLoss : public ceres::LossFunction {
 public:
  explicit ConvexLoss(double c) : c_(c) {}
  void Evaluate(double s, double rho[3]) const override {
    rho[0] = s + c_ * s * s;
    rho[1] = 1 + 2 * c_ * s;
    rho[2] = 2 * c_;
  }

 private:
  double c_;
};

struct CeresEvaluation {
  double cost = 0;
  Eigen::VectorXd residuals, gradient;
  Eigen::MatrixXd jacobian;
};

CeresEvaluation EvaluateWithCeres(ceres::Problem& problem, const std::vector<double*>& blocks) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  std::vector<double> r, g;
  ceres::CRSMatrix crs;
  CeresEvaluation out;
  EXPECT_TRUE(problem.Evaluate(eo, &out.cost, &r, &g, &crs));
  out.residuals = Eigen::Map<Eigen::VectorXd>(r.data(), r.size());
  out.gradient = Eigen::Map<Eigen::VectorXd>(g.data(), g.size());
  out.jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int i = crs.rows[row]; i < crs.rows[row + 1]; ++i) {
      out.jacobian(row, crs.cols[i]) = crs.values[i];
    }
  }
  return out;
}

std::unique_ptr<ceres::LossFunction> MakeTestLoss(int which) {
  switch (which) {
    case 0:
      return std::make_unique<ceres::HuberLoss>(0.5);
    case 1:
      return std::make_unique<ceres::CauchyLoss>(0.5);
    case 2:
      return std::make_unique<ConvexLoss>(0.3);
    case 3:
      return std::make_unique<ceres::TukeyLoss>(0.5);  // flat: ρ' = 0 out there
    case 4:
      return std::make_unique<ceres::SoftLOneLoss>(2.0);
  }
  return nullptr;  // plain squared loss
}

class LinearizeTest : public ::testing::TestWithParam<int> {
 protected:
  // A 4-residual VIO factor several σ off, so every loss is in its robust part.
  VioMotionFactor vio_{Pose4(1.0, 0.2, 0.1, 0.3), Matrix4::Identity() * 4};
  Vector4 a_{0.5, -1.0, 0.2, 0.4}, b_{1.9, -0.1, 0.6, 0.5};
};

TEST_P(LinearizeTest, CorrectedResidualAndJacobianEqualCeres) {
  const std::unique_ptr<ceres::LossFunction> loss = MakeTestLoss(GetParam());
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  problem.AddResidualBlock(&vio_, loss.get(), a_.data(), b_.data());
  const CeresEvaluation want = EvaluateWithCeres(problem, {a_.data(), b_.data()});

  FactorView view;
  view.id = 7;
  view.cost = &vio_;
  view.loss = loss.get();
  view.keys = {VariableKey{0, 1}, VariableKey{0, 2}};
  view.values = {a_.data(), b_.data()};
  const LinearizedFactor got = LinearizeFactor(view);
  EXPECT_EQ(got.state_blocks, std::vector<int>({0, 1}));
  EXPECT_NEAR(got.cost, want.cost, 1e-12 * want.cost);
  EXPECT_LT((got.residual - want.residuals).norm(), 1e-12 * want.residuals.norm() + 1e-300);
  EXPECT_LT((got.jacobian - want.jacobian).norm(), 1e-12 * want.jacobian.norm() + 1e-300);
  // The Gauss–Newton system Ceres builds from them: H = JᵀJ, b = gradient.
  const NormalEquations ne = BuildNormalEquations({view}, view.keys);
  const Eigen::MatrixXd H = want.jacobian.transpose() * want.jacobian;
  EXPECT_LT((ne.H - H).norm(), 1e-12 * H.norm() + 1e-300);
  EXPECT_LT((ne.b - want.gradient).norm(), 1e-12 * want.gradient.norm() + 1e-300);
  EXPECT_NEAR(ne.cost, want.cost, 1e-12 * want.cost);
}

TEST_P(LinearizeTest, ConstantBlockContributesThroughTheResidualOnly) {
  const std::unique_ptr<ceres::LossFunction> loss = MakeTestLoss(GetParam());
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  problem.AddResidualBlock(&vio_, loss.get(), a_.data(), b_.data());
  problem.SetParameterBlockConstant(a_.data());
  const CeresEvaluation want = EvaluateWithCeres(problem, {b_.data()});

  FactorView view;
  view.cost = &vio_;
  view.loss = loss.get();
  view.keys = {VariableKey{0, 1}, VariableKey{0, 2}};
  view.values = {a_.data(), b_.data()};
  view.constant = {true, false};
  const LinearizedFactor got = LinearizeFactor(view);
  EXPECT_EQ(got.state_blocks, std::vector<int>({1}));
  ASSERT_EQ(got.jacobian.cols(), 4);
  EXPECT_LT((got.residual - want.residuals).norm(), 1e-12 * want.residuals.norm() + 1e-300);
  EXPECT_LT((got.jacobian - want.jacobian).norm(), 1e-12 * want.jacobian.norm() + 1e-300);
  const NormalEquations ne = BuildNormalEquations({view}, {VariableKey{0, 2}});
  EXPECT_LT((ne.b - want.gradient).norm(), 1e-12 * want.gradient.norm() + 1e-300);
}

std::string LossName(const ::testing::TestParamInfo<int>& info) {
  const char* names[] = {"Huber", "Cauchy", "Convex", "Tukey", "SoftLOne", "Squared"};
  return names[info.param];
}

INSTANTIATE_TEST_SUITE_P(Losses, LinearizeTest, ::testing::Values(0, 1, 2, 3, 4, 5), LossName);

TEST(LossCorrectorTest, SecondOrderBranchIsNotJustScaling) {
  // Guards the Convex case above against silently testing √ρ' scaling only.
  const ConvexLoss loss(0.3);
  Eigen::VectorXd r(2);
  r << 1.0, 2.0;
  Eigen::MatrixXd J(2, 2);
  J << 1.0, 0.0, 0.5, 1.0;
  const double s = r.squaredNorm();
  const LossCorrector c(&loss, s);
  Eigen::MatrixXd Jc = J;
  c.CorrectJacobian(r, Jc);
  Eigen::VectorXd rc = r;
  c.CorrectResidual(rc);
  const double rho1 = 1 + 0.6 * s;
  const double alpha = 1 - std::sqrt(1 + 2 * s * 0.6 / rho1);
  const Eigen::MatrixXd want =
      std::sqrt(rho1) * (Eigen::MatrixXd::Identity(2, 2) - alpha * r * r.transpose() / s) * J;
  EXPECT_LT((Jc - want).norm(), 1e-14);
  EXPECT_GT((Jc - std::sqrt(rho1) * J).norm(), 0.1);
  EXPECT_LT((rc - std::sqrt(rho1) / (1 - alpha) * r).norm(), 1e-14);
  // The gradient is still ρ'·Jᵀr, whatever α.
  EXPECT_LT((Jc.transpose() * rc - rho1 * J.transpose() * r).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(c.cost(), 0.5 * (s + 0.3 * s * s));
}

TEST(BuildNormalEquationsTest, SeveralRobustFactorsEqualCeres) {
  Vector4 x0(0, 0, 0, 0.1), x1(1.1, 0.1, 0.0, 0.2), x2(0.3, 2.0, 0.5, -3.1), x3(5, 5, 1, 3.1);
  const VariableKey k0{0, 0}, k1{0, 1}, k2{1, 0}, k3{2, 0};
  VioMotionFactor vio(Pose4(1.0, 0.0, 0.0, 0.1), Matrix4::Identity() * 20);
  RangeObservation m;
  m.range_m = 1.5;  // far off the 2.0 m truth: robust
  m.sigma_m = 0.1;
  UwbRangeFactor r02(m), r13(m);
  PosePriorFactor anchor(Pose4(0, 0, 0, 0), Matrix4::Identity() * 100);
  PosePriorFactor weak(Pose4(0.4, 2.1, 0.4, -3.0), Matrix4::Identity());  // x2 observable
  ceres::CauchyLoss cauchy(1.0);
  ConvexLoss convex(0.1);
  ceres::HuberLoss huber(1.0);

  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  problem.AddResidualBlock(&vio, &huber, x0.data(), x1.data());
  problem.AddResidualBlock(&r02, &cauchy, x0.data(), x2.data());
  problem.AddResidualBlock(&r13, &convex, x1.data(), x3.data());
  problem.AddResidualBlock(&anchor, nullptr, x0.data());
  problem.AddResidualBlock(&weak, nullptr, x2.data());
  problem.SetParameterBlockConstant(x3.data());
  // Ceres' column order: x2, x0, x1 (any order, as long as both agree).
  const CeresEvaluation want = EvaluateWithCeres(problem, {x2.data(), x0.data(), x1.data()});

  auto view = [](FactorId id, const ceres::CostFunction* c, const ceres::LossFunction* l,
                 std::vector<VariableKey> keys, std::vector<const double*> values) {
    FactorView v;
    v.id = id;
    v.cost = c;
    v.loss = l;
    v.keys = std::move(keys);
    v.values = std::move(values);
    return v;
  };
  std::vector<FactorView> views = {
      view(1, &vio, &huber, {k0, k1}, {x0.data(), x1.data()}),
      view(2, &r02, &cauchy, {k0, k2}, {x0.data(), x2.data()}),
      view(3, &r13, &convex, {k1, k3}, {x1.data(), x3.data()}),
      view(4, &anchor, nullptr, {k0}, {x0.data()}),
      view(5, &weak, nullptr, {k2}, {x2.data()}),
  };
  views[2].constant = {false, true};
  const NormalEquations ne = BuildNormalEquations(views, {k2, k0, k1});
  const Eigen::MatrixXd H = want.jacobian.transpose() * want.jacobian;
  EXPECT_LT((ne.H - H).norm(), 1e-12 * H.norm() + 1e-300);
  EXPECT_LT((ne.b - want.gradient).norm(), 1e-12 * want.gradient.norm() + 1e-300);
  EXPECT_NEAR(ne.cost, want.cost, 1e-12 * want.cost);

  // One Gauss–Newton step from (H, b) is Ceres' own first step with an
  // unlimited trust region.
  const Eigen::VectorXd step = -ne.H.ldlt().solve(ne.b);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 1;
  so.initial_trust_region_radius = 1e16;
  so.logging_type = ceres::SILENT;
  const Vector4 before0 = x0, before1 = x1, before2 = x2;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  ASSERT_GE(summary.iterations.size(), 2u);
  ASSERT_TRUE(summary.iterations[1].step_is_successful);
  Eigen::VectorXd ceres_step(12);
  ceres_step << x2 - before2, x0 - before0, x1 - before1;
  EXPECT_LT((ceres_step - step).norm(), 1e-9 * step.norm()) << ceres_step.transpose() << "\n"
                                                            << step.transpose();
}

TEST(BuildNormalEquationsTest, RejectsBadViews) {
  VioMotionFactor vio(Pose4(1.0, 0.0, 0.0, 0.1), Matrix4::Identity());
  Vector4 a = Vector4::Zero(), b = Vector4::Ones();
  FactorView v;
  v.cost = &vio;
  v.keys = {VariableKey{0, 0}, VariableKey{0, 1}};
  v.values = {a.data(), b.data()};
  EXPECT_THROW(BuildNormalEquations({v}, {VariableKey{0, 0}}), std::invalid_argument);
  EXPECT_NO_THROW(BuildNormalEquations({v}, v.keys));
  FactorView bad = v;
  bad.values.pop_back();
  EXPECT_THROW(LinearizeFactor(bad), std::invalid_argument);
  bad = v;
  bad.constant = {true};
  EXPECT_THROW(LinearizeFactor(bad), std::invalid_argument);
  b[0] = NAN;
  EXPECT_THROW(LinearizeFactor(v), std::runtime_error);
}

}  // namespace
}  // namespace swarmfuse::marginalization
