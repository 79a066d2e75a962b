#include "eval/export.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "eval/error_detail.h"
#include "eval/testing_run.h"

namespace swarmfuse::eval {
namespace {

namespace fs = std::filesystem;

std::vector<std::vector<double>> ReadNumbers(const fs::path& path, size_t columns) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ss(line);
    std::vector<double> v;
    for (double x; ss >> x;) v.push_back(x);
    EXPECT_TRUE(ss.eof()) << path << ": " << line;
    EXPECT_EQ(v.size(), columns) << path << ": " << line;
    rows.push_back(v);
  }
  return rows;
}

// A TUM row back to a Pose4; the quaternion must be a unit rotation about z.
Pose4 FromTum(const std::vector<double>& r) {
  const Eigen::Quaterniond q(r[7], r[4], r[5], r[6]);
  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
  EXPECT_EQ(r[4], 0.0);
  EXPECT_EQ(r[5], 0.0);
  return Pose4FromPose6({r[1], r[2], r[3]}, q);
}

Pose4 FromKitti(const std::vector<double>& r) {
  Eigen::Matrix3d R;
  R << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  return Pose4FromPose6({r[3], r[7], r[11]}, Eigen::Quaterniond(R));
}

TEST(ExportTest, LinesReadBackExactly) {
  const Pose4 p(1.0 / 3, -2.5e-7, 12345.678901234, -3.0);
  std::istringstream tum(TumLine(17.123456789012, p));
  std::vector<double> t;
  for (double x; tum >> x;) t.push_back(x);
  ASSERT_EQ(t.size(), 8u);
  EXPECT_EQ(t[0], 17.123456789012);
  EXPECT_TRUE(FromTum(t).IsApprox(p, 1e-12));
  std::istringstream kitti(KittiLine(p));
  std::vector<double> k;
  for (double x; kitti >> x;) k.push_back(x);
  ASSERT_EQ(k.size(), 12u);
  EXPECT_TRUE(FromKitti(k).IsApprox(p, 1e-12));
}

// The exported files, read with a reader of their own, give back eval's
// samples, and an APE RMSE from the files equals eval's, pair by pair.
TEST(ExportTest, FilesReproduceEvalsRmse) {
  const SwarmLog log = testing::MakeTruthLog();
  const ReplayResult run = testing::MakeRun(log);
  const EvalReport report = Evaluate(log, run);
  const auto samples = ScoredSamples(log, run);
  for (auto format : {TrajectoryFormat::kTum, TrajectoryFormat::kKitti}) {
    const fs::path dir = testing::FreshDir(format == TrajectoryFormat::kTum ? "tum" : "kitti");
    const auto pairs =
        ExportTrajectories(samples, RelativeEstimate::Kind::kPrediction, format, dir);
    ASSERT_EQ(pairs.size(), 6u);
    for (const ExportedPair& p : pairs) {
      const bool tum = format == TrajectoryFormat::kTum;
      const auto est = ReadNumbers(dir / p.estimate_file, tum ? 8 : 12);
      const auto gt = ReadNumbers(dir / p.truth_file, tum ? 8 : 12);
      ASSERT_EQ(est.size(), p.n);
      ASSERT_EQ(gt.size(), p.n);
      std::vector<double> stamps;
      if (!tum) {
        for (const auto& r : ReadNumbers(dir / p.times_file, 1)) stamps.push_back(r[0]);
        ASSERT_EQ(stamps.size(), p.n);
      }
      double sq = 0, sq_yaw = 0;
      for (size_t i = 0; i < p.n; ++i) {
        const Pose4 e = tum ? FromTum(est[i]) : FromKitti(est[i]);
        const Pose4 g = tum ? FromTum(gt[i]) : FromKitti(gt[i]);
        EXPECT_EQ(tum ? est[i][0] : stamps[i], tum ? gt[i][0] : stamps[i]);
        sq += (e.p() - g.p()).squaredNorm();
        sq_yaw += std::pow(WrapAngle(e.yaw() - g.yaw()), 2);
      }
      const PairReport* want = nullptr;
      for (const auto& r : report.pairs) {
        if (r.observer == p.observer && r.target == p.target) want = &r;
      }
      ASSERT_NE(want, nullptr);
      EXPECT_EQ(p.n, want->realtime.n);
      EXPECT_NEAR(std::sqrt(sq / p.n), want->realtime.rmse_pos_m, 1e-12);
      EXPECT_NEAR(std::sqrt(sq_yaw / p.n) * 180 / M_PI, want->realtime.rmse_yaw_deg, 1e-9);
    }
    std::ifstream index(dir / "pairs.csv");
    std::string header;
    std::getline(index, header);
    EXPECT_EQ(header, "observer,target,stream,n,estimate,truth,times");
    for (const auto& e : fs::directory_iterator(dir)) {
      EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos);
    }
    fs::remove_all(dir);
  }
}

TEST(ExportTest, WithoutTruthOnlyTheEstimates) {
  const SwarmLog log = testing::MakeTruthLog();
  const ReplayResult run = testing::MakeRun(log);
  const fs::path dir = testing::FreshDir("no_truth");
  const auto pairs = ExportTrajectories(UnscoredSamples(run), RelativeEstimate::Kind::kSolve,
                                        TrajectoryFormat::kTum, dir);
  ASSERT_EQ(pairs.size(), 6u);
  for (const ExportedPair& p : pairs) {
    EXPECT_TRUE(p.truth_file.empty());
    EXPECT_TRUE(fs::exists(dir / p.estimate_file));
    EXPECT_EQ(ReadNumbers(dir / p.estimate_file, 8).size(), p.n);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace swarmfuse::eval
