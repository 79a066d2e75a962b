#include "factors/loss.h"

#include <gtest/gtest.h>

#include <cmath>

#include "factors/jacobian_mode.h"
#include "factors/noise.h"

namespace swarmfuse {
namespace {

double Rho(const ceres::LossFunction& loss, double s) {
  double rho[3];
  loss.Evaluate(s, rho);
  return rho[0];
}

TEST(Loss, NoneIsNull) { EXPECT_EQ(MakeLoss({LossKind::kNone, 1.0}), nullptr); }

TEST(Loss, HuberShapeAndScale) {
  const auto loss = MakeLoss({LossKind::kHuber, 2.0});
  ASSERT_NE(loss, nullptr);
  EXPECT_DOUBLE_EQ(Rho(*loss, 1.0), 1.0);                 // quadratic inside a² = 4
  EXPECT_DOUBLE_EQ(Rho(*loss, 16.0), 2 * 2 * 4.0 - 4.0);  // 2a√s − a² outside
}

TEST(Loss, CauchyShapeAndScale) {
  const auto loss = MakeLoss({LossKind::kCauchy, 3.0});
  ASSERT_NE(loss, nullptr);
  for (double s : {0.5, 9.0, 100.0}) EXPECT_NEAR(Rho(*loss, s), 9.0 * std::log1p(s / 9.0), 1e-12);
}

TEST(Loss, RejectsBadScale) {
  EXPECT_THROW(MakeLoss({LossKind::kHuber, 0.0}), std::invalid_argument);
  EXPECT_THROW(MakeLoss({LossKind::kCauchy, -1.0}), std::invalid_argument);
  EXPECT_THROW(MakeLoss({LossKind::kHuber, NAN}), std::invalid_argument);
  EXPECT_EQ(MakeLoss({LossKind::kNone, NAN}), nullptr);  // scale unused
}

TEST(Loss, ParsesNames) {
  EXPECT_EQ(ParseLossKind("none"), LossKind::kNone);
  EXPECT_EQ(ParseLossKind("huber"), LossKind::kHuber);
  EXPECT_EQ(ParseLossKind("Cauchy"), LossKind::kCauchy);
  for (LossKind k : {LossKind::kNone, LossKind::kHuber, LossKind::kCauchy})
    EXPECT_EQ(ParseLossKind(LossKindName(k)), k);
  EXPECT_FALSE(LossKindFromString("tukey").has_value());
  try {
    ParseLossKind("hubr");
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("\"hubr\""), std::string::npos) << msg;
    EXPECT_NE(msg.find("none, huber, cauchy"), std::string::npos) << msg;
  }
}

// Inline and Ceres' losses agree bit for bit, so stacks keep their results.
TEST(InlineLoss, EqualsCeresLossExactly) {
  for (LossKind kind : {LossKind::kNone, LossKind::kHuber, LossKind::kCauchy}) {
    for (double scale : {0.5, 1.345, 2.0}) {
      const LossOptions o{kind, scale};
      const InlineLoss inline_loss(o);
      const auto ceres_loss = MakeLoss(o);
      for (double s : {0.0, 1e-9, 0.1, 0.25, 1.0, 1.809, 4.0, 37.5, 1e6}) {
        double a[3], b[3] = {s, 1.0, 0.0};
        inline_loss.Evaluate(s, a);
        if (ceres_loss) ceres_loss->Evaluate(s, b);
        for (int i = 0; i < 3; ++i) EXPECT_EQ(a[i], b[i]) << LossKindName(kind) << " s " << s;
        EXPECT_EQ(inline_loss.IsQuadraticAt(s), a[0] == s && a[1] == 1.0 && a[2] == 0.0)
            << LossKindName(kind) << " s " << s;
      }
    }
  }
  EXPECT_THROW(InlineLoss({LossKind::kCauchy, 0.0}), std::invalid_argument);
}

TEST(JacobianMode, ParsesNames) {
  EXPECT_EQ(ParseJacobianMode("analytic"), JacobianMode::kAnalytic);
  EXPECT_EQ(ParseJacobianMode("AutoDiff"), JacobianMode::kAutoDiff);
  EXPECT_EQ(JacobianModeName(JacobianMode::kAutoDiff), "autodiff");
  EXPECT_THROW(ParseJacobianMode("numeric"), std::invalid_argument);
}

TEST(Noise, SqrtInformationFromCovariance) {
  Eigen::Matrix3d A;
  A << 2, 0.3, -0.1, 0.3, 1, 0.2, -0.1, 0.2, 0.5;
  const Eigen::Matrix3d L = SqrtInformationFromCovariance<3>(A);
  EXPECT_TRUE((L.transpose() * L * A).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_TRUE(L.isUpperTriangular());
  EXPECT_GT(L.diagonal().minCoeff(), 0.0);
  EXPECT_THROW(SqrtInformationFromCovariance<3>(Eigen::Matrix3d::Zero()), std::invalid_argument);
  EXPECT_THROW(SqrtInformationFromSigmas<2>(Eigen::Vector2d(1.0, 0.0)), std::invalid_argument);
  EXPECT_TRUE(SqrtInformationFromSigmas<2>(Eigen::Vector2d(0.5, 4.0))
                  .isApprox(Eigen::Matrix2d(Eigen::Vector2d(2.0, 0.25).asDiagonal())));
}

}  // namespace
}  // namespace swarmfuse
