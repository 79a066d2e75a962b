#include "io/importers/range_oracle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace swarmfuse::importers {
namespace {

// Drone 1 at the origin, drone 2 at (3, 4, 0) with one antenna 1 m above its
// origin, truth for 0..2 s; ranges at 0.5 s (0.1 m long), 1.0 s (1 m long)
// and 5.0 s (no truth).
SwarmLog TwoDrones() {
  SwarmLog log;
  log.meta.drones = {1, 2};
  log.meta.antennas[2] = {Eigen::Vector3d(0, 0, 1)};
  for (int k = 0; k <= 20; ++k) {
    log.groundtruth.push_back(
        {0.1 * k, 1, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()});
    log.groundtruth.push_back(
        {0.1 * k, 2, Eigen::Vector3d(3, 4, 0), Eigen::Quaterniond::Identity()});
  }
  const double d = std::sqrt(26.0);
  // t, from, to, range_m, std_m
  log.uwb = {{0.5, 1, 2, d + 0.1, 0.2}, {1.0, 1, 2, d + 1.0, 0.2}, {5.0, 1, 2, 4.0, 0.2}};
  return log;
}

TEST(RangeOracleTest, ExactIsTheTrueAntennaDistance) {
  SwarmLog log = TwoDrones();
  const RangeOracleCounts c = RewriteRangesFromTruth(log, {});
  EXPECT_EQ(c.read, 3u);
  EXPECT_EQ(c.rewritten, 2u);
  EXPECT_EQ(c.no_truth, 1u);
  ASSERT_EQ(log.uwb.size(), 3u);
  EXPECT_NEAR(log.uwb[0].range_m, std::sqrt(26.0), 1e-12);  // through the lever arm
  EXPECT_NEAR(log.uwb[1].range_m, std::sqrt(26.0), 1e-12);
  EXPECT_EQ(log.uwb[0].std_m, 0.02);
  EXPECT_EQ(log.uwb[2].range_m, 4.0);  // no truth: as it was
  EXPECT_EQ(log.uwb[2].std_m, 0.2);
}

TEST(RangeOracleTest, GaussIsSeededNoiseAroundTheTruth) {
  RangeOracleOptions o;
  o.mode = RangeOracleMode::kGauss;
  o.value = 0.1;
  SwarmLog a = TwoDrones(), b = TwoDrones(), other = TwoDrones();
  RewriteRangesFromTruth(a, o);
  RewriteRangesFromTruth(b, o);
  o.seed = 8;
  RewriteRangesFromTruth(other, o);
  EXPECT_EQ(a.uwb[0].range_m, b.uwb[0].range_m);
  EXPECT_NE(a.uwb[0].range_m, other.uwb[0].range_m);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(std::abs(a.uwb[i].range_m - std::sqrt(26.0)), 0.5);
    EXPECT_EQ(a.uwb[i].std_m, 0.1);
  }
}

TEST(RangeOracleTest, InliersDropsTheRangesOffByMore) {
  RangeOracleOptions o;
  o.mode = RangeOracleMode::kInliers;
  o.value = 0.25;
  SwarmLog log = TwoDrones();
  const RangeOracleCounts c = RewriteRangesFromTruth(log, o);
  EXPECT_EQ(c.dropped, 1u);
  EXPECT_EQ(c.rewritten, 0u);
  ASSERT_EQ(log.uwb.size(), 2u);
  EXPECT_NEAR(log.uwb[0].range_m, std::sqrt(26.0) + 0.1, 1e-12);  // the log's own
  EXPECT_EQ(log.uwb[1].t, 5.0);
  EXPECT_EQ(DescribeRangeOracle(o), "inliers 0.25");
}

TEST(RangeOracleTest, RefusesALogWithoutTruthAndAMissingValue) {
  SwarmLog log = TwoDrones();
  RangeOracleOptions o;
  o.mode = RangeOracleMode::kGauss;
  EXPECT_THROW(RewriteRangesFromTruth(log, o), std::invalid_argument);  // value 0
  log.groundtruth.clear();
  EXPECT_THROW(RewriteRangesFromTruth(log, {}), std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse::importers
