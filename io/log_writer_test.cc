#include "io/log_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "io/atomic_file.h"
#include "io/csv_reader.h"
#include "io/log_reader.h"
#include "io/testing_log.h"

namespace swarmfuse::io {
namespace {

namespace fs = std::filesystem;
using testing::FreshDir;
using testing::MakeFullLog;

// Bit equality, so 0.1 vs 0.1000000000000001 fails and NaN equals NaN.
bool BitEqual(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

template <typename Derived>
void ExpectBitEqual(const Eigen::MatrixBase<Derived>& a, const Eigen::MatrixBase<Derived>& b,
                    const std::string& what) {
  ASSERT_EQ(a.size(), b.size());
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(BitEqual(a.derived().data()[i], b.derived().data()[i]))
        << what << "[" << i << "]: " << a.derived().data()[i] << " vs " << b.derived().data()[i];
  }
}

void ExpectBitEqual(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b,
                    const std::string& what) {
  ExpectBitEqual(a.coeffs(), b.coeffs(), what);
}

void ExpectBitEqual(double a, double b, const std::string& what) {
  EXPECT_TRUE(BitEqual(a, b)) << what << ": " << a << " vs " << b;
}

TEST(LogWriterTest, RoundTripIsBitExact) {
  const SwarmLog in = MakeFullLog();
  const fs::path dir = FreshDir("roundtrip");
  WriteLog(in, dir);
  const SwarmLog out = ReadLog(dir);

  const LogMeta &a = in.meta, &b = out.meta;
  EXPECT_EQ(a.drones, b.drones);
  ASSERT_EQ(a.antennas.size(), b.antennas.size());
  for (const auto& [id, arms] : a.antennas) {
    ASSERT_EQ(arms.size(), b.antennas.at(id).size());
    for (size_t i = 0; i < arms.size(); ++i) ExpectBitEqual(arms[i], b.antennas.at(id)[i], "arm");
  }
  ASSERT_EQ(a.range_calibration.size(), b.range_calibration.size());
  for (const auto& [pair, cal] : a.range_calibration) {
    ExpectBitEqual(cal.bias_m, b.range_calibration.at(pair).bias_m, "bias");
    ExpectBitEqual(cal.scale, b.range_calibration.at(pair).scale, "scale");
  }
  ASSERT_TRUE(b.camera);
  ExpectBitEqual(a.camera->fx, b.camera->fx, "fx");
  ExpectBitEqual(a.camera->fy, b.camera->fy, "fy");
  ExpectBitEqual(a.camera->cx, b.camera->cx, "cx");
  ExpectBitEqual(a.camera->cy, b.camera->cy, "cy");
  EXPECT_EQ(a.camera->width, b.camera->width);
  EXPECT_EQ(a.camera->height, b.camera->height);
  ExpectBitEqual(a.camera->p_body_camera, b.camera->p_body_camera, "p_body_camera");
  ExpectBitEqual(a.camera->q_body_camera, b.camera->q_body_camera, "q_body_camera");
  EXPECT_EQ(a.detection_frame, b.detection_frame);
  ExpectBitEqual(a.noise.uwb_std_m, b.noise.uwb_std_m, "uwb_std_m");
  ExpectBitEqual(a.noise.uwb_outlier_rate, b.noise.uwb_outlier_rate, "uwb_outlier_rate");
  ExpectBitEqual(a.noise.vio_pos_drift_per_m, b.noise.vio_pos_drift_per_m, "pos drift");
  ExpectBitEqual(a.noise.vio_yaw_drift_rad_per_s, b.noise.vio_yaw_drift_rad_per_s, "yaw drift");
  ExpectBitEqual(a.noise.det_bearing_px, b.noise.det_bearing_px, "det_bearing_px");
  ExpectBitEqual(a.noise.det_depth_coeff, b.noise.det_depth_coeff, "det_depth_coeff");
  EXPECT_EQ(a.provenance.kind, b.provenance.kind);
  EXPECT_EQ(a.provenance.scenario, b.provenance.scenario);
  EXPECT_EQ(a.provenance.seed, b.provenance.seed);
  EXPECT_EQ(a.provenance.software_version, b.provenance.software_version);
  EXPECT_EQ(a.provenance.notes, b.provenance.notes);

  // MakeFullLog is already in (t, id) order, so rows correspond one to one.
  ASSERT_EQ(in.vio.size(), out.vio.size());
  for (size_t i = 0; i < in.vio.size(); ++i) {
    const VioSample &x = in.vio[i], &y = out.vio[i];
    ExpectBitEqual(x.t, y.t, "vio t");
    EXPECT_EQ(x.drone, y.drone);
    ExpectBitEqual(x.p, y.p, "vio p");
    ExpectBitEqual(x.q, y.q, "vio q");
    ExpectBitEqual(x.v, y.v, "vio v");
  }
  ASSERT_EQ(in.groundtruth.size(), out.groundtruth.size());
  for (size_t i = 0; i < in.groundtruth.size(); ++i) {
    const GroundTruthSample &x = in.groundtruth[i], &y = out.groundtruth[i];
    ExpectBitEqual(x.t, y.t, "gt t");
    EXPECT_EQ(x.drone, y.drone);
    ExpectBitEqual(x.p, y.p, "gt p");
    ExpectBitEqual(x.q, y.q, "gt q");
  }
  ASSERT_EQ(in.uwb.size(), out.uwb.size());
  for (size_t i = 0; i < in.uwb.size(); ++i) {
    const UwbRange &x = in.uwb[i], &y = out.uwb[i];
    ExpectBitEqual(x.t, y.t, "uwb t");
    EXPECT_EQ(x.from, y.from);
    EXPECT_EQ(x.to, y.to);
    ExpectBitEqual(x.range_m, y.range_m, "range");
    ExpectBitEqual(x.std_m, y.std_m, "std_m");
    ExpectBitEqual(x.power_dbm, y.power_dbm, "power_dbm");
    EXPECT_EQ(x.from_antenna, y.from_antenna);
    EXPECT_EQ(x.to_antenna, y.to_antenna);
  }
  ASSERT_EQ(in.detections.size(), out.detections.size());
  for (size_t i = 0; i < in.detections.size(); ++i) {
    const Detection &x = in.detections[i], &y = out.detections[i];
    ExpectBitEqual(x.t, y.t, "det t");
    EXPECT_EQ(x.observer, y.observer);
    EXPECT_EQ(x.target, y.target);
    ExpectBitEqual(x.p, y.p, "det p");
    ExpectBitEqual(x.cov, y.cov, "det cov");
    ASSERT_EQ(x.bbox.has_value(), y.bbox.has_value());
    if (x.bbox) {
      ExpectBitEqual(x.bbox->u, y.bbox->u, "u");
      ExpectBitEqual(x.bbox->v, y.bbox->v, "v");
      ExpectBitEqual(x.bbox->w, y.bbox->w, "w");
      ExpectBitEqual(x.bbox->h, y.bbox->h, "h");
    }
  }
}

TEST(LogWriterTest, WritingTwiceGivesIdenticalBytes) {
  const SwarmLog log = MakeFullLog();
  const fs::path a = FreshDir("bytes_a"), b = FreshDir("bytes_b");
  WriteLog(log, a);
  WriteLog(ReadLog(a), b);  // also through a read, which must not perturb anything
  WriteLog(log, b / "again");
  for (const char* f : {"meta.yaml", "vio.csv", "uwb.csv", "detections.csv", "groundtruth.csv"}) {
    const auto ta = ReadFileText(a / f), tb = ReadFileText(b / f),
               tc = ReadFileText(b / "again" / f);
    ASSERT_TRUE(ta && tb && tc) << f;
    EXPECT_FALSE(ta->empty()) << f;
    EXPECT_EQ(*ta, *tb) << f;
    EXPECT_EQ(*ta, *tc) << f;
  }
}

TEST(LogWriterTest, RowsAreSortedByTimeThenIdWithTiesInInputOrder) {
  SwarmLog log = MakeFullLog();
  SwarmLog shuffled = log;
  std::reverse(shuffled.vio.begin(), shuffled.vio.end());
  std::reverse(shuffled.uwb.begin(), shuffled.uwb.end());
  const fs::path a = FreshDir("sorted_a"), b = FreshDir("sorted_b");
  WriteLog(log, a);
  WriteLog(shuffled, b);
  EXPECT_EQ(*ReadFileText(a / "vio.csv"), *ReadFileText(b / "vio.csv"));
  EXPECT_EQ(*ReadFileText(a / "uwb.csv"), *ReadFileText(b / "uwb.csv"));
}

TEST(LogWriterTest, OptionalColumnsAndFilesOnlyWhenUsed) {
  SwarmLog log = MakeFullLog();
  log.groundtruth.clear();
  log.detections.clear();
  for (UwbRange& r : log.uwb) {
    r.std_m = r.power_dbm = kUnknown;
    r.from_antenna = r.to_antenna = 0;
  }
  const fs::path dir = FreshDir("minimal");
  WriteLog(MakeFullLog(), dir);  // a stale groundtruth.csv must go
  WriteLog(log, dir);
  EXPECT_FALSE(fs::exists(dir / "groundtruth.csv"));
  EXPECT_EQ(*ReadFileText(dir / "detections.csv"),
            "t,observer,target,x,y,z,c_xx,c_xy,c_xz,c_yy,c_yz,c_zz\n");
  EXPECT_EQ(ReadFileText(dir / "uwb.csv")->substr(0, 19), "t,from,to,range_m\n0");
  const SwarmLog back = ReadLog(dir);
  EXPECT_TRUE(back.groundtruth.empty());
  EXPECT_TRUE(back.detections.empty());
  EXPECT_EQ(back.uwb.size(), log.uwb.size());
}

TEST(LogWriterTest, TrackIdsAndDetectionTruthRoundTrip) {
  SwarmLog log = MakeFullLog();
  ASSERT_GE(log.detections.size(), 2u);
  log.detections[0].track_id = 5;
  log.detections[0].target = kAnonymousDrone;
  log.detection_truth = {
      {log.detections[0].t, log.detections[0].observer, 5, kAnonymousDrone},
      {log.detections[0].t, log.detections[0].observer, 6, log.meta.drones.back()}};
  const fs::path dir = FreshDir("tracks");
  WriteLog(log, dir);
  const SwarmLog back = ReadLog(dir);
  ASSERT_EQ(back.detections.size(), log.detections.size());
  int tracked = 0;
  for (const Detection& d : back.detections) tracked += d.track_id == 5;
  EXPECT_EQ(tracked, 1);
  for (const Detection& d : back.detections) EXPECT_TRUE(d.track_id == 5 || d.track_id == kNoTrack);
  ASSERT_EQ(back.detection_truth.size(), 2u);
  EXPECT_EQ(back.detection_truth[0].drone, kAnonymousDrone);
  EXPECT_EQ(back.detection_truth[1].track_id, 6);
  // A negative track id is refused at its file, line and column.
  std::string text = *ReadFileText(dir / "detection_truth.csv");
  text.replace(text.find(",5,"), 3, ",-5,");
  WriteFileAtomic(dir / "detection_truth.csv", text);
  try {
    ReadLog(dir);
    FAIL() << "expected LogError";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("detection_truth.csv:2: column 'track'"),
              std::string::npos)
        << e.what();
  }
  // Without truth rows the file goes (a stale one would pass for this log's).
  log.detection_truth.clear();
  WriteLog(log, dir);
  EXPECT_FALSE(fs::exists(dir / "detection_truth.csv"));
}

TEST(LogWriterTest, HeightsRoundTripAndTheFileIsOptional) {
  SwarmLog log = MakeFullLog();
  const DroneId a = log.meta.drones.front(), b = log.meta.drones.back();
  log.heights = {{0.2, b, 1.25, kUnknown}, {0.1, a, 0.5, 0.02}, {0.2, a, 0.75, kUnknown}};
  const fs::path dir = FreshDir("heights");
  WriteLog(log, dir);
  EXPECT_EQ(ReadFileText(dir / "height.csv")->substr(0, 22), "t,drone,range_m,std_m\n");
  const SwarmLog back = ReadLog(dir);
  ASSERT_EQ(back.heights.size(), 3u);
  // Sorted by (t, drone); unknown σ stays unknown.
  EXPECT_EQ(back.heights[0].t, 0.1);
  EXPECT_EQ(back.heights[0].std_m, 0.02);
  EXPECT_EQ(back.heights[1].drone, a);
  EXPECT_EQ(back.heights[1].range_m, 0.75);
  EXPECT_TRUE(std::isnan(back.heights[1].std_m));
  EXPECT_EQ(back.heights[2].drone, b);
  EXPECT_EQ(back.heights[2].range_m, 1.25);
  const ValidationReport report = ValidateLog(dir);
  ASSERT_TRUE(report.ok());
  bool listed = false;
  for (const auto& s : report.summary->streams)
    listed = listed || (s.name == "height" && s.count == 3);
  EXPECT_TRUE(listed);
  // Without heights the file goes, and a log without one reads.
  log.heights.clear();
  WriteLog(log, dir);
  EXPECT_FALSE(fs::exists(dir / "height.csv"));
  EXPECT_TRUE(ReadLog(dir).heights.empty());
}

TEST(LogWriterTest, CameraFrameLogReadsBackToTheSameYawAlignedDetections) {
  SwarmLog log = MakeFullLog();
  log.meta.detection_frame = DetectionFrame::kCamera;
  // Keep detections inside each observer's VIO span.
  log.detections.erase(std::remove_if(log.detections.begin(), log.detections.end(),
                                      [](const Detection& d) { return d.t > 1.9; }),
                       log.detections.end());
  const fs::path dir = FreshDir("camera_frame");
  WriteLog(log, dir);
  const SwarmLog back = ReadLog(dir);
  EXPECT_EQ(back.meta.detection_frame, DetectionFrame::kCamera);
  ASSERT_EQ(back.detections.size(), log.detections.size());
  for (size_t i = 0; i < log.detections.size(); ++i) {
    EXPECT_LT((back.detections[i].p - log.detections[i].p).norm(), 1e-12);
    EXPECT_LT((back.detections[i].cov - log.detections[i].cov).norm(), 1e-14);
  }
  // The file really is in the camera frame: the optical axis (camera z) is
  // body x, and every target is about 3 m ahead, so z is about 3 in the file.
  ASSERT_LT(
      (log.meta.camera->q_body_camera * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(),
      1e-12);
  IssueSink sink = IssueSink::Throwing();
  CsvReader csv("detections.csv", *ReadFileText(dir / "detections.csv"), sink);
  ASSERT_TRUE(csv.ReadHeader());
  const int z_col = csv.Find("z");
  int rows = 0;
  while (csv.Next()) {
    double z = 0;
    ASSERT_TRUE(csv.GetDouble(z_col, z));
    EXPECT_GT(z, 1.0) << "line " << csv.line();
    ++rows;
  }
  EXPECT_EQ(rows, static_cast<int>(log.detections.size()));
}

TEST(LogWriterTest, RefusesToWriteWhatCannotBeRead) {
  SwarmLog log = MakeFullLog();
  log.uwb[3].range_m = std::numeric_limits<double>::infinity();
  const fs::path dir = FreshDir("nonfinite");
  try {
    WriteLog(log, dir);
    FAIL() << "expected LogError";
  } catch (const LogError& e) {
    EXPECT_EQ(e.issue().file, (dir / "uwb.csv").string());
    EXPECT_EQ(e.issue().line, 5);  // header, then rows in order
    EXPECT_EQ(e.issue().column, "range_m");
  }
  EXPECT_FALSE(fs::exists(dir)) << "nothing is written for a bad log";

  SwarmLog stray = MakeFullLog();
  stray.vio[2].drone = 9;
  try {
    WriteLog(stray, FreshDir("stray_id"));
    FAIL() << "expected LogError";
  } catch (const LogError& e) {
    EXPECT_EQ(e.issue().line, 4);
    EXPECT_EQ(e.issue().column, "drone");
  }

  SwarmLog cam = MakeFullLog();
  cam.meta.detection_frame = DetectionFrame::kCamera;
  cam.detections.back().t = 100.0;  // beyond the observer's VIO
  EXPECT_THROW(WriteLog(cam, FreshDir("no_vio")), LogError);
}

}  // namespace
}  // namespace swarmfuse::io
