#include "io/importers/miluv_importer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "io/importers/testing_data.h"
#include "io/importers/truth_check.h"
#include "io/log_error.h"
#include "io/log_reader.h"
#include "io/log_writer.h"

namespace swarmfuse::importers {
namespace {

namespace fs = std::filesystem;

const StreamStats& Stream(const ImportReport& r, const std::string& prefix) {
  for (const StreamStats& s : r.streams) {
    if (s.name.rfind(prefix, 0) == 0) return s;
  }
  throw std::runtime_error("no stream " + prefix);
}

TEST(MiluvImporterTest, ImportsCirObstacles) {
  SWARMFUSE_REQUIRE_DATASET(src, "miluv/cirObstacles_3_random_0");
  MiluvOptions o;
  o.src = src;
  o.anchors = false;
  const ImportResult r = ImportMiluv(o);
  const SwarmLog& log = r.log;

  EXPECT_EQ(log.meta.drones, (std::vector<DroneId>{1, 2, 3}));
  EXPECT_TRUE(log.meta.anchors.empty());
  EXPECT_EQ(r.report.drone_names.at(2), "ifo002");
  ASSERT_EQ(log.meta.antennas.size(), 3u);
  for (const auto& [id, arms] : log.meta.antennas) EXPECT_EQ(arms.size(), 2u) << id;
  EXPECT_NEAR(log.meta.antennas.at(1)[0].x(), 0.13189, 1e-9);  // tag 10 of ifo001

  // ~78 s of 100 Hz mocap for 3 drones; ~80 ranges per drone, each logged by
  // both ends.
  EXPECT_GT(log.groundtruth.size(), 20000u);
  EXPECT_GT(log.uwb.size(), 100u);
  EXPECT_LT(log.uwb.size(), 160u);
  const StreamStats& uwb = Stream(r.report, "uwb_range");
  EXPECT_EQ(uwb.duplicates, log.uwb.size());
  EXPECT_GT(uwb.dropped.at("to/from fixed anchors (excluded)"), 150u);
  for (const UwbRange& u : log.uwb) {
    EXPECT_TRUE(u.from >= 1 && u.from <= 3 && u.to >= 1 && u.to <= 3 && u.from != u.to);
    EXPECT_TRUE(u.from_antenna == 0 || u.from_antenna == 1);
    EXPECT_TRUE(u.to_antenna == 0 || u.to_antenna == 1);
    EXPECT_GT(u.std_m, 0.0);
  }

  // Calibrated ranges against the truth through the lever arms.
  const ErrorStats e = ComputeErrorStats(UwbRangeErrors(log, TruthTrack(log.groundtruth, 0.1)));
  EXPECT_GT(e.count, 100u);
  EXPECT_LT(std::abs(e.median), 0.1);
  EXPECT_LT(e.robust_sigma, 0.3);

  // Each drone's VIO is in its own frame: not the world frame.
  std::set<DroneId> with_vio;
  for (const VioSample& s : log.vio) with_vio.insert(s.drone);
  EXPECT_EQ(with_vio.size(), 3u);
  EXPECT_GT((log.vio.front().p - log.groundtruth.front().p).norm(), 0.5);

  // ~30 Hz heights per drone, those below the sensor's minimum range dropped.
  const StreamStats& height = Stream(r.report, "height");
  EXPECT_GT(height.read, 7000u);
  EXPECT_GT(height.dropped.at("height below the sensor's minimum range (0.3 m)"), 500u);
  EXPECT_EQ(log.heights.size(), height.kept);
  std::set<DroneId> with_height;
  for (const HeightSample& h : log.heights) {
    with_height.insert(h.drone);
    EXPECT_GE(h.range_m, 0.3);
    EXPECT_GT(h.std_m, 0.0);
  }
  EXPECT_EQ(with_height.size(), 3u);

  const fs::path dir = testing::TempDir("miluv");
  io::WriteLog(log, dir);
  const SwarmLog back = io::ReadLog(dir);
  EXPECT_EQ(back.heights.size(), log.heights.size());
  EXPECT_EQ(back.uwb.size(), log.uwb.size());
  EXPECT_EQ(back.vio.size(), log.vio.size());
  EXPECT_EQ(back.groundtruth.size(), log.groundtruth.size());
  EXPECT_EQ(back.meta.provenance.kind, "imported");
  EXPECT_EQ(back.meta.provenance.dataset, "MiLUV");
  EXPECT_EQ(back.meta.provenance.sequence, "cirObstacles_3_random_0");
  fs::remove_all(dir);
}

TEST(MiluvImporterTest, RawRangeIsTheUncalibratedColumn) {
  SWARMFUSE_REQUIRE_DATASET(src, "miluv/cirObstacles_3_random_0");
  MiluvOptions o;
  o.src = src;
  o.max_duration_s = 30;
  const ImportResult cal = ImportMiluv(o);
  o.raw_range = true;
  const ImportResult raw = ImportMiluv(o);
  ASSERT_EQ(cal.log.uwb.size(), raw.log.uwb.size());
  double diff = 0;
  for (size_t i = 0; i < cal.log.uwb.size(); ++i) {
    diff += raw.log.uwb[i].range_m - cal.log.uwb[i].range_m;
  }
  EXPECT_GT(diff / cal.log.uwb.size(), 0.02);  // the calibration removes a positive bias
  EXPECT_LT(cal.log.uwb.back().t - cal.log.groundtruth.front().t, 31.0);
}

// The default drift is about 1% of the distance travelled: the RMS over many
// seeds of the end drift relative to the path length.
TEST(MiluvImporterTest, SyntheticVioDriftIsAboutOnePercent) {
  SWARMFUSE_REQUIRE_DATASET(src, "miluv/cirObstacles_3_random_0");
  MiluvOptions o;
  o.src = src;
  const ImportResult r = ImportMiluv(o);
  double sum_sq = 0;
  int n = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    VioSynthesisOptions v;
    v.seed = seed;
    VioSynthesisInfo info;
    SynthesizeSwarmVio(r.log.groundtruth, r.log.meta.drones, v, &info);
    for (const auto& [id, drift] : info.end_drift_m) {
      const double ratio = drift / info.mean_path_length_m;
      sum_sq += ratio * ratio;
      ++n;
    }
  }
  const double rms = std::sqrt(sum_sq / n);
  EXPECT_GT(rms, 0.006);
  EXPECT_LT(rms, 0.016);
}

// A tiny MiLUV-shaped sequence with irregular, duplicated and out-of-order
// rows; no dataset needed.
class MiluvSyntheticTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing::TempDir("miluv_synthetic");
    fs::create_directories(root_ / "config" / "uwb");
    Write("config/uwb/tags.yaml",
          "ifo001:\n  \"10\": \"[0.1, 0, 0]\"\n  \"11\": \"[-0.1, 0, 0]\"\n"
          "ifo002:\n  \"20\": \"[0.1, 0, 0]\"\n  \"21\": \"[-0.1, 0, 0]\"\n");
    Write("config/uwb/anchors.yaml", "\"0\":\n  \"0\": \"[0, 0, 2]\"\n");
    for (int d : {1, 2}) {
      const std::string dir = "seq/ifo00" + std::to_string(d);
      fs::create_directories(root_ / dir);
      std::string mocap =
          "timestamp,pose.position.x,pose.position.y,pose.position.z,pose.orientation.x,"
          "pose.orientation.y,pose.orientation.z,pose.orientation.w\n";
      // Irregular spacing, one gap, one repeated row, one row out of order.
      const double times[] = {0.0, 0.013, 0.021, 0.5, 0.5, 0.51, 0.49, 0.7, 1.0};
      for (double t : times) {
        mocap += std::to_string(t) + "," + std::to_string(d * 2.0 + t) + ",0,1,0,0,0,1\n";
      }
      Write(dir + "/mocap.csv", mocap);
    }
    // Quoted pair column with a comma, as in the real files.
    const std::string header = "range,from_id,to_id,pair,std,timestamp\n";
    const std::string shared = "2.1,10,20,\"(10, 20)\",0.2,0.3\n";
    Write("seq/ifo001/uwb_range.csv", header + "5.0,10,0,\"(10, 0)\",0.2,0.1\n" + shared +
                                          "2.0,11,21,\"(11, 21)\",0.2,0.6\n" +
                                          "1.9,11,20,\"(11, 20)\",,0.4\n");
    Write("seq/ifo002/uwb_range.csv", header + shared + "2.2,20,11,\"(20, 11)\",0.2,0.8\n");
  }
  void TearDown() override { fs::remove_all(root_); }
  // The import is refused with an io::LogError naming this file, line and
  // column, its message containing `text`.
  void ExpectImportError(const std::string& file, int line, const std::string& column,
                         const std::string& text) {
    MiluvOptions o;
    o.src = root_ / "seq";
    try {
      ImportMiluv(o);
      FAIL() << "expected a LogError";
    } catch (const io::LogError& e) {
      EXPECT_NE(e.issue().file.find(file), std::string::npos) << e.issue().file;
      EXPECT_EQ(e.issue().line, line);
      EXPECT_EQ(e.issue().column, column);
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  }
  void Write(const std::string& rel, const std::string& text) {
    std::ofstream(root_ / rel) << text;
  }
  fs::path root_;
};

TEST_F(MiluvSyntheticTest, SortsDeduplicatesAndCounts) {
  MiluvOptions o;
  o.src = root_ / "seq";
  o.anchors = false;
  const ImportResult r = ImportMiluv(o);
  const StreamStats& gt = Stream(r.report, "mocap");
  EXPECT_EQ(gt.read, 18u);
  EXPECT_EQ(gt.out_of_order, 2u);  // 0.49 after 0.51, per drone
  EXPECT_EQ(gt.duplicates, 2u);    // the repeated 0.5
  // 0.021 s follows 0.013 s by 8 ms, under 0.75 × the median period (13 ms):
  // reception-time jitter, dropped for each drone.
  EXPECT_EQ(gt.dropped.at("stamped < 0.75 period after the previous row (jitter)"), 2u);
  EXPECT_EQ(gt.kept, 14u);
  for (size_t i = 1; i < r.log.groundtruth.size(); ++i) {
    EXPECT_LE(r.log.groundtruth[i - 1].t, r.log.groundtruth[i].t);
  }
  const StreamStats& uwb = Stream(r.report, "uwb_range");
  EXPECT_EQ(uwb.read, 6u);
  EXPECT_EQ(uwb.dropped.at("to/from fixed anchors (excluded)"), 1u);
  EXPECT_EQ(uwb.duplicates, 1u);
  EXPECT_EQ(uwb.out_of_order, 1u);  // 0.4 after 0.6 from drone 1
  ASSERT_EQ(r.log.uwb.size(), 4u);
  EXPECT_EQ(r.log.uwb[0].t, 0.3);
  EXPECT_EQ(r.log.uwb[1].t, 0.4);
  EXPECT_TRUE(std::isnan(r.log.uwb[1].std_m));  // empty std → unknown
  EXPECT_EQ(r.log.uwb[1].from_antenna, 1);
  EXPECT_EQ(r.log.uwb[1].to_antenna, 0);
  EXPECT_EQ(r.log.uwb[3].from, 2);

  const fs::path out = root_ / "log";
  io::WriteLog(r.log, out);
  EXPECT_EQ(io::ReadLog(out).uwb.size(), 4u);
  // No height.csv: no height stream, and a note says so.
  EXPECT_TRUE(r.log.heights.empty());
  EXPECT_FALSE(fs::exists(out / "height.csv"));
  bool noted = false;
  for (const auto& n : r.report.notes) noted = noted || n.find("no height.csv for ifo001") == 0;
  EXPECT_TRUE(noted);
}

TEST_F(MiluvSyntheticTest, ReadsHeightsAndDropsThoseBelowTheMinimumRange) {
  Write("seq/ifo001/height.csv", "timestamp,range\n0.1,0.29\n0.3,1.0\n0.2,0.9\n0.4,\n");
  MiluvOptions o;
  o.src = root_ / "seq";
  o.anchors = false;
  const ImportResult r = ImportMiluv(o);
  const StreamStats& h = Stream(r.report, "height");
  EXPECT_EQ(h.read, 4u);
  EXPECT_EQ(h.out_of_order, 1u);
  EXPECT_EQ(h.dropped.at("height below the sensor's minimum range (0.3 m)"), 1u);
  EXPECT_EQ(h.dropped.at("no height value"), 1u);
  ASSERT_EQ(r.log.heights.size(), 2u);
  EXPECT_EQ(r.log.heights[0].t, 0.2);  // sorted
  EXPECT_EQ(r.log.heights[1].range_m, 1.0);
  EXPECT_EQ(r.log.heights[1].drone, 1);
  const fs::path out = root_ / "log";
  io::WriteLog(r.log, out);
  EXPECT_EQ(io::ReadLog(out).heights.size(), 2u);
  // ifo002 has none: noted.
  bool noted = false;
  for (const auto& n : r.report.notes) noted = noted || n.find("no height.csv for ifo002") == 0;
  EXPECT_TRUE(noted);
}

TEST_F(MiluvSyntheticTest, BadHeightNamesFileLineAndColumn) {
  Write("seq/ifo001/height.csv", "timestamp,range\n0.1,1.0\n0.2,high\n");
  ExpectImportError("ifo001/height.csv", 3, "range", "'high'");
}

TEST_F(MiluvSyntheticTest, BadNumberNamesFileLineAndColumn) {
  Write("seq/ifo002/mocap.csv",
        "timestamp,pose.position.x,pose.position.y,pose.position.z,pose.orientation.x,"
        "pose.orientation.y,pose.orientation.z,pose.orientation.w\n0,0,0,0,0,0,0,1\n"
        "0.1,0,zero,0,0,0,0,1\n");
  ExpectImportError("ifo002/mocap.csv", 3, "pose.position.y", "'zero'");
}

TEST_F(MiluvSyntheticTest, ImplausibleLeverArmNamesTagFileAndLine) {
  Write("config/uwb/tags.yaml",
        "ifo001:\n  \"10\": \"[0.1, 0, 0]\"\n  \"11\": \"[-0.1, 0, 0]\"\n"
        "ifo002:\n  \"20\": \"[0.1, 0, 0]\"\n  \"21\": \"[-0.1, 0, -8106]\"\n");
  ExpectImportError("tags.yaml", 6, "ifo002.21", "beyond ±100 m");
}

TEST_F(MiluvSyntheticTest, ImplausibleRangeNamesFileLineAndColumn) {
  Write("seq/ifo002/uwb_range.csv",
        "range,from_id,to_id,pair,std,timestamp\n2.1,20,10,\"(20, 10)\",0.2,0.3\n"
        "212750,20,11,\"(20, 11)\",0.2,0.8\n");
  ExpectImportError("ifo002/uwb_range.csv", 3, "range", "within 100000 m");
}

}  // namespace
TEST(MiluvImporterTest, ImportsTheAnchorsAsOneFixedNode) {
  SWARMFUSE_REQUIRE_DATASET(src, "miluv/cirObstacles_3_random_0");
  MiluvOptions o;
  o.src = src;
  const ImportResult r = ImportMiluv(o);
  const SwarmLog& log = r.log;
  EXPECT_EQ(log.meta.drones, (std::vector<DroneId>{1, 2, 3}));
  ASSERT_EQ(log.meta.anchors, (std::vector<DroneId>{kMiluvAnchorNode}));
  const auto& anchors = log.meta.antennas.at(kMiluvAnchorNode);
  ASSERT_EQ(anchors.size(), 6u);
  EXPECT_NEAR(anchors[0].x(), 3.273827392578125, 1e-12);  // constellation "0", anchor 0
  EXPECT_NEAR(anchors[5].y(), 3.65854248046875, 1e-12);

  // The anchor ranges reach their anchor: a wrong antenna index would be off
  // by metres (the anchors are 3-7 m apart).
  std::vector<double> errors;
  const TruthTrack truth(log.groundtruth, 0.1);
  for (const UwbRange& u : log.uwb) {
    if (u.from != kMiluvAnchorNode && u.to != kMiluvAnchorNode) continue;
    if (const auto e = UwbRangeError(log, truth, u)) errors.push_back(*e);
  }
  const ErrorStats e = ComputeErrorStats(errors);
  EXPECT_GT(e.count, 150u);
  EXPECT_LT(std::abs(e.median), 0.1);
  EXPECT_LT(e.robust_sigma, 0.2);

  // A node that never moves, on the floor of the anchors' (mocap) frame.
  size_t vio = 0;
  for (const VioSample& v : log.vio) {
    if (v.drone != kMiluvAnchorNode) continue;
    ++vio;
    ASSERT_EQ(v.p, Eigen::Vector3d::Zero());
    ASSERT_EQ(v.q.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  }
  EXPECT_GT(vio, 5000u);
  for (const HeightSample& h : log.heights) {
    if (h.drone == kMiluvAnchorNode) ASSERT_EQ(h.range_m, 0.0);
  }
}

TEST_F(MiluvSyntheticTest, AnAnchorRangeJoinsTheAnchorNode) {
  Write("config/uwb/anchors.yaml", "\"0\":\n  \"0\": \"[0, 0, 2]\"\n  \"4\": \"[1, 0, 2]\"\n");
  MiluvOptions o;
  o.src = root_ / "seq";
  const ImportResult r = ImportMiluv(o);
  ASSERT_EQ(r.log.meta.anchors, (std::vector<DroneId>{kMiluvAnchorNode}));
  ASSERT_EQ(r.log.meta.antennas.at(kMiluvAnchorNode).size(), 2u);
  ASSERT_EQ(r.log.uwb.size(), 5u);
  const UwbRange& u = r.log.uwb[0];  // "5.0,10,0" at 0.1 s
  EXPECT_EQ(u.t, 0.1);
  EXPECT_EQ(u.from, 1);
  EXPECT_EQ(u.from_antenna, 0);
  EXPECT_EQ(u.to, kMiluvAnchorNode);
  EXPECT_EQ(u.to_antenna, 0);
  // The log holds the node and reads back; its rows are not drones'.
  const fs::path out = root_ / "log";
  io::WriteLog(r.log, out);
  const SwarmLog back = io::ReadLog(out);
  EXPECT_EQ(back.meta.anchors, r.log.meta.anchors);
  EXPECT_EQ(back.meta.drones, (std::vector<DroneId>{1, 2}));
  EXPECT_EQ(back.uwb.size(), 5u);
}

TEST_F(MiluvSyntheticTest, AConstellationTheFileLacksIsAnError) {
  MiluvOptions o;
  o.src = root_ / "seq";
  o.anchor_constellation = "2b";
  try {
    ImportMiluv(o);
    FAIL() << "expected a LogError";
  } catch (const io::LogError& e) {
    EXPECT_NE(e.issue().file.find("anchors.yaml"), std::string::npos) << e.issue().file;
    EXPECT_EQ(e.issue().column, "2b");
    EXPECT_NE(std::string(e.what()).find("no anchor constellation"), std::string::npos);
  }
}

}  // namespace swarmfuse::importers
