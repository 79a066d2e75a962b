#include "io/importers/murp_importer.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "core/pose4.h"
#include "io/importers/testing_data.h"
#include "io/importers/truth_check.h"
#include "io/log_reader.h"
#include "io/log_writer.h"

namespace swarmfuse::importers {
namespace {

namespace fs = std::filesystem;

const StreamStats& Stream(const ImportReport& r, size_t i) { return r.streams.at(i); }

TEST(MurpImporterTest, Trial13MeanRange) {
  SWARMFUSE_REQUIRE_DATASET(src, "murp");
  MurpOptions o;
  o.src = src;
  o.trial = 13;
  const ImportResult r = ImportMurp(o);
  const SwarmLog& log = r.log;
  EXPECT_EQ(log.meta.drones, (std::vector<DroneId>{1, 2, 3}));
  EXPECT_TRUE(log.meta.antennas.empty());  // one antenna at each agent's origin
  // 177 s at 1 Hz: 177 poses per agent (each repeated in 4 of the 6 files),
  // 3 agent pairs × 177 ranges.
  EXPECT_EQ(log.groundtruth.size(), 3u * 177);
  EXPECT_EQ(Stream(r.report, 0).duplicates, 6u * 2 * 177 - 3 * 177);
  EXPECT_EQ(log.uwb.size(), 3u * 177);
  EXPECT_EQ(Stream(r.report, 1).dropped.at("reverse direction (same measurement as A→B)"), 531u);
  for (const UwbRange& u : log.uwb) {
    EXPECT_LT(u.from, u.to);
    EXPECT_EQ(u.std_m, kMurpMeanRangeStdM);
  }
  // The mean range is close to the centre distance: a few cm bias, ~0.16 m σ.
  const ErrorStats e = ComputeErrorStats(UwbRangeErrors(log, TruthTrack(log.groundtruth, 1.5)));
  EXPECT_EQ(e.count, log.uwb.size());
  EXPECT_LT(std::abs(e.median), 0.15);
  EXPECT_LT(e.stddev, 0.25);
  // Agent 1 stands still in trials 13–15.
  const auto len = PathLengths(log.groundtruth);
  EXPECT_LT(len.at(1), 1.0);
  EXPECT_GT(len.at(2), 10.0);

  const fs::path dir = testing::TempDir("murp");
  io::WriteLog(log, dir);
  const SwarmLog back = io::ReadLog(dir);
  EXPECT_EQ(back.uwb.size(), log.uwb.size());
  EXPECT_EQ(back.vio.size(), log.vio.size());
  EXPECT_EQ(back.meta.provenance.dataset, "MURP");
  EXPECT_EQ(back.meta.provenance.sequence, "trial 13");
  fs::remove_all(dir);
}

TEST(MurpImporterTest, Trials16And17AllAgentsMove) {
  SWARMFUSE_REQUIRE_DATASET(src, "murp");
  for (const auto& [trial, rows] : {std::pair{16, 211u}, std::pair{17, 220u}}) {
    SCOPED_TRACE(trial);
    MurpOptions o;
    o.src = src;
    o.trial = trial;
    o.vio.rate_hz = kMurpVioRateHz;
    const ImportResult r = ImportMurp(o);
    const SwarmLog& log = r.log;
    EXPECT_EQ(log.meta.drones, (std::vector<DroneId>{1, 2, 3}));
    EXPECT_EQ(log.groundtruth.size(), 3u * rows);
    EXPECT_EQ(log.uwb.size(), 3u * rows);
    const auto len = PathLengths(log.groundtruth);
    for (DroneId d : {1, 2, 3}) {
      EXPECT_GT(len.at(d), 30.0) << "agent " << d;  // measured 51-92 m (1 Hz poses)
    }
    // VIO resampled from the 1 Hz poses at 100 Hz: no gap an estimator
    // would refuse to interpolate over.
    std::map<DroneId, std::vector<Time>> t;
    for (const VioSample& v : log.vio) t[v.drone].push_back(v.t);
    for (auto& [d, ts] : t) {
      std::sort(ts.begin(), ts.end());
      EXPECT_NEAR(ts.size(), (ts.back() - ts.front()) * kMurpVioRateHz + 1, 1.0);
      for (size_t i = 1; i < ts.size(); ++i) ASSERT_LT(ts[i] - ts[i - 1], 0.0101);
    }
  }
}

TEST(MurpImporterTest, Trial13PerAntennaFitsTheRing) {
  SWARMFUSE_REQUIRE_DATASET(src, "murp");
  MurpOptions o;
  o.src = src / "parsed";
  o.trial = 13;
  o.per_antenna = true;
  o.max_duration_s = 40;
  const ImportResult r = ImportMurp(o);
  const SwarmLog& log = r.log;
  ASSERT_EQ(log.meta.antennas.size(), 3u);
  for (const auto& [id, arms] : log.meta.antennas) {
    ASSERT_EQ(arms.size(), 6u);
    for (const Eigen::Vector3d& a : arms) {
      EXPECT_NEAR(a.head<2>().norm(), 0.32, 0.005) << id;
      EXPECT_NEAR(a.z(), 0.0, 0.005) << id;
    }
  }
  EXPECT_EQ(log.uwb.size(), 36u * 3 * 41);
  const ErrorStats e = ComputeErrorStats(UwbRangeErrors(log, TruthTrack(log.groundtruth, 1.5)));
  EXPECT_LT(std::abs(e.median), 0.1);
  const fs::path dir = testing::TempDir("murp_pairs");
  io::WriteLog(log, dir);
  EXPECT_EQ(io::ReadLog(dir).uwb.size(), log.uwb.size());
  fs::remove_all(dir);
}

// With a calibration trial, per-antenna lever arms and range biases come from
// its truth, not this trial's: the same ring, a bias per agent pair.
TEST(MurpImporterTest, PerAntennaArmsFromAnotherTrial) {
  SWARMFUSE_REQUIRE_DATASET(src, "murp");
  MurpOptions o;
  o.src = src / "parsed";
  o.trial = 13;
  o.per_antenna = true;
  o.calibration_trial = 14;
  o.max_duration_s = 20;
  const ImportResult r = ImportMurp(o);
  ASSERT_EQ(r.log.meta.antennas.size(), 3u);
  for (const auto& [id, arms] : r.log.meta.antennas) {
    ASSERT_EQ(arms.size(), 6u);
    for (const Eigen::Vector3d& a : arms) EXPECT_NEAR(a.head<2>().norm(), 0.32, 0.005) << id;
  }
  ASSERT_EQ(r.log.meta.range_calibration.size(), 3u);
  for (const auto& [pair, c] : r.log.meta.range_calibration) EXPECT_LT(std::abs(c.bias_m), 0.3);
  EXPECT_NE(r.log.meta.provenance.notes.find("range bias from trial 14"), std::string::npos);
  const bool noted = std::any_of(r.report.notes.begin(), r.report.notes.end(), [](const auto& n) {
    return n.rfind("from calibration trial 14: lever arms fitted", 0) == 0;
  });
  EXPECT_TRUE(noted);
}

// Biases estimated on trial 14 remove most of trial 13's per-pair bias.
TEST(MurpImporterTest, CalibrationFromAnotherTrial) {
  SWARMFUSE_REQUIRE_DATASET(src, "murp");
  MurpOptions o;
  o.src = src;
  o.trial = 13;
  o.calibration_trial = 14;
  const ImportResult r = ImportMurp(o);
  const SwarmLog& log = r.log;
  ASSERT_EQ(log.meta.range_calibration.size(), 3u);
  const TruthTrack truth(log.groundtruth, 1.5);
  std::map<std::pair<DroneId, DroneId>, std::pair<double, double>> sums;  // raw, corrected
  for (const UwbRange& u : log.uwb) {
    const auto a = truth.At(u.from, u.t), b = truth.At(u.to, u.t);
    ASSERT_TRUE(a && b);
    const double d = (a->p - b->p).norm();
    const RangeCalibration& c = log.meta.range_calibration.at({u.from, u.to});
    sums[{u.from, u.to}].first += (u.range_m - d) / 177;
    sums[{u.from, u.to}].second += (c.scale * u.range_m - c.bias_m - d) / 177;
  }
  for (const auto& [pair, s] : sums) {
    EXPECT_GT(std::abs(s.first), 0.08) << pair.first << "-" << pair.second;
    EXPECT_LT(std::abs(s.second), 0.05) << pair.first << "-" << pair.second;
  }
  EXPECT_LT(log.uwb.front().std_m, kMurpMeanRangeStdM);  // σ left after calibration
  const fs::path dir = testing::TempDir("murp_cal");
  io::WriteLog(log, dir);
  EXPECT_EQ(io::ReadLog(dir).meta.range_calibration.size(), 3u);
  fs::remove_all(dir);
}

TEST(MurpImporterTest, MissingTrialSaysWhichArePresent) {
  SWARMFUSE_REQUIRE_DATASET(src, "murp");
  MurpOptions o;
  o.src = src;
  o.trial = 99;
  try {
    ImportMurp(o);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("trials present: "), std::string::npos) << e.what();
  }
}

TEST(MurpRotationTest, IsRxRyRz) {
  const Eigen::Matrix3d R = MurpRotation(10, -20, 30);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(-20 * M_PI / 180, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitZ()))
                                       .toRotationMatrix();
  EXPECT_TRUE(R.isApprox(expected, 1e-12));
  EXPECT_NEAR(YawFromQuaternion(Eigen::Quaterniond(MurpRotation(0, 0, 30))), M_PI / 6, 1e-12);
}

// A two-agent trial written by hand: one empty range, rows repeated across
// the two files, and a time going backwards.
TEST(MurpImporterTest, SyntheticTrialOrdersAndCounts) {
  const fs::path root = testing::TempDir("murp_synthetic");
  fs::create_directories(root / "parsed" / "05");
  std::string header = "t";
  for (const char* p : {"A_", "B_"}) {
    for (const char* k : {"x", "y", "z", "roll", "pitch", "yaw"})
      header += std::string(",") + p + k;
  }
  header += ",r\n";
  // Agent 1 at x ≈ 0 with yaw 0, agent 2 at x ≈ 3 with yaw 90°.
  const auto row = [](double t, double ax, double bx, const std::string& r) {
    const bool a_is_1 = ax < 1;
    return fmt::format("{},{},0,1,0,0,{},{},0,1,0,0,{},{}\n", t, ax, a_is_1 ? 0 : 90, bx,
                       a_is_1 ? 90 : 0, r);
  };
  std::ofstream(root / "parsed/05/05_base-1_targ-2_win-1_step-1.csv")
      << header << row(0, 0, 3, "3.1") << row(2, 0, 3.2, "3.0") << row(1, 0, 3.1, "")
      << row(3, 0, 3.3, "3.4");
  std::ofstream(root / "parsed/05/05_base-2_targ-1_win-1_step-1.csv")
      << header << row(0, 3, 0, "3.1") << row(1, 3.1, 0, "3.2") << row(2, 3.2, 0, "3.0")
      << row(3, 3.3, 0, "3.4");
  MurpOptions o;
  o.src = root;
  o.trial = 5;
  const ImportResult r = ImportMurp(o);
  EXPECT_EQ(r.log.groundtruth.size(), 8u);
  EXPECT_EQ(Stream(r.report, 0).duplicates, 8u);
  EXPECT_EQ(Stream(r.report, 0).out_of_order, 2u);  // t = 1 after t = 2, both agents
  ASSERT_EQ(r.log.uwb.size(), 3u);
  EXPECT_EQ(Stream(r.report, 1).dropped.at("empty value"), 1u);
  EXPECT_EQ(Stream(r.report, 1).out_of_order, 0u);
  EXPECT_EQ(r.log.uwb[1].t, 2.0);
  // Agent 2 faces +y: yaw 90°.
  const GroundTruthSample& g = r.log.groundtruth[1];
  EXPECT_EQ(g.drone, 2);
  EXPECT_NEAR(YawFromQuaternion(g.q), M_PI / 2, 1e-12);
  io::WriteLog(r.log, root / "log");
  EXPECT_EQ(io::ReadLog(root / "log").uwb.size(), 3u);
  fs::remove_all(root);
}

}  // namespace
}  // namespace swarmfuse::importers
