// NEES of estimates with a covariance: the number itself, the χ² bound, and
// Evaluate's per-pair and pooled figures.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "eval/metrics.h"

namespace swarmfuse::eval {
namespace {

TEST(NeesTest, IsTheMahalanobisNormOfTheError) {
  EXPECT_NEAR(NeesBound95(), 9.487729, 1e-6);  // χ²₄(0.95), tables
  NeesAccumulator acc;
  const Pose4 truth(1, 2, 3, 0.1);
  Matrix4 cov = Matrix4::Zero();
  cov.diagonal() << 0.01, 0.04, 0.09, 0.0001;
  // Errors of one σ on every axis: NEES 4. Of three σ on x alone: 9.
  EXPECT_TRUE(acc.Add(Pose4(1.1, 2.2, 3.3, 0.11), cov, truth));
  EXPECT_TRUE(acc.Add(Pose4(1.3, 2, 3, 0.1), cov, truth));
  // A yaw error across ±π is wrapped: 2π − 0.02 away is 0.02 away (2 σ).
  EXPECT_TRUE(acc.Add(Pose4(1, 2, 3, 0.1 - 2 * M_PI + 0.02), cov, truth));
  EXPECT_FALSE(acc.Add(truth, Matrix4::Zero(), truth));  // not positive definite
  const NeesStats s = acc.Finish();
  EXPECT_EQ(s.n, 3u);
  EXPECT_NEAR(s.mean, (4.0 + 9.0 + 4.0) / 3.0, 1e-9);
  EXPECT_NEAR(s.inside_95, 1.0, 1e-12);  // 9 < 9.49
  NeesAccumulator far;
  far.Add(Pose4(1.4, 2, 3, 0.1), cov, truth);  // 16: outside
  acc.Merge(far);
  EXPECT_NEAR(acc.Finish().inside_95, 0.75, 1e-12);
}

TEST(NeesTest, EvaluateReportsItPerPairOnlyForEstimatesWithACovariance) {
  SwarmLog log;
  log.meta.drones = {0, 1};
  for (double t : {0.0, 1.0, 2.0}) {
    VioSample v;
    v.t = t;
    log.vio.push_back(v);
    log.groundtruth.push_back({t, 0, Eigen::Vector3d(0, 0, 0), Eigen::Quaterniond::Identity()});
    log.groundtruth.push_back({t, 1, Eigen::Vector3d(2, 0, 0), Eigen::Quaterniond::Identity()});
  }
  ReplayResult r;
  r.init_events.push_back({0.0, 0, 1, false, 0.0});
  RelativeEstimate e;
  e.observer = 0;
  e.target = 1;
  e.kind = RelativeEstimate::Kind::kSolve;
  e.t = 1.0;
  e.pose = Pose4(2.2, 0, 0, 0);  // 2 σ in x
  e.covariance = Matrix4::Identity() * 0.01;
  r.estimates.push_back(e);
  e.t = 1.5;
  e.covariance.reset();  // not counted
  r.estimates.push_back(e);
  const EvalReport report = Evaluate(log, r);
  ASSERT_EQ(report.pairs.size(), 2u);
  EXPECT_EQ(report.pairs[0].nees.n, 1u);
  EXPECT_NEAR(report.pairs[0].nees.mean, 4.0, 1e-9);
  EXPECT_EQ(report.pairs[1].nees.n, 0u);
  EXPECT_EQ(report.nees.n, 1u);
  EXPECT_NE(FormatReport(report).find("NEES mean 4.00"), std::string::npos) << FormatReport(report);
}

// MAE next to RMSE: errors (3, 4, 0) m and (0, 0, 0) m with yaws 10° and
// −30° give RMSE √12.5 m and MAE 2.5 m; yaw MAE 20°.
TEST(ErrorAccumulatorTest, MeanAbsoluteErrorsBesideTheRmse) {
  ErrorAccumulator acc;
  const Pose4 truth(1, 2, 3, 0.5);
  acc.Add(Pose4(4, 6, 3, 0.5 + 10 * M_PI / 180), truth);
  acc.Add(Pose4(1, 2, 3, 0.5 - 30 * M_PI / 180), truth);
  const ErrorStats s = acc.Finish();
  EXPECT_NEAR(s.rmse_pos_m, std::sqrt(12.5), 1e-12);
  EXPECT_NEAR(s.mae_pos_m, 2.5, 1e-12);
  EXPECT_NEAR(s.mae_yaw_deg, 20.0, 1e-9);
  EXPECT_NEAR(s.rmse_yaw_deg, std::sqrt(500.0), 1e-9);
}

// The horizontal error leaves z out, and the flagged share counts samples:
// errors (3, 4, 12) m flagged and (0, 0, −2) m not give xy RMSE √12.5 m, xy
// MAE 2.5 m and a share of ½ (merged from two accumulators).
TEST(ErrorAccumulatorTest, HorizontalErrorsAndTheZAmbiguousShare) {
  ErrorAccumulator a, b;
  const Pose4 truth(1, 2, 3, 0.5);
  a.Add(truth * Pose4(3, 4, 12, 0), truth, /*z_ambiguous=*/true);
  b.Add(truth * Pose4(0, 0, -2, 0), truth);
  a.Merge(b);
  const ErrorStats s = a.Finish();
  EXPECT_NEAR(s.rmse_xy_m, std::sqrt(12.5), 1e-12);
  EXPECT_NEAR(s.mae_xy_m, 2.5, 1e-12);
  EXPECT_NEAR(s.rmse_z_m, std::sqrt(74.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.z_ambiguous_share, 0.5);
  EvalReport report;
  report.realtime = s;
  EXPECT_NE(FormatReport(report).find("z ambiguous: 50.0% of the real-time samples"),
            std::string::npos)
      << FormatReport(report);
  report.realtime.z_ambiguous_share = 0;
  EXPECT_EQ(FormatReport(report).find("z ambiguous"), std::string::npos);
}

}  // namespace
}  // namespace swarmfuse::eval
