#include "io/log_reader.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>

#include "io/csv_reader.h"
#include "io/log_writer.h"
#include "io/testing_log.h"

namespace swarmfuse::io {
namespace {

namespace fs = std::filesystem;
using testing::FreshDir;
using testing::MakeFullLog;

fs::path SourceDir() {
  const char* env = std::getenv("SWARMFUSE_SOURCE_DIR");
  return env ? fs::path(env) : fs::current_path();
}

fs::path BrokenLog(const std::string& name) {
  return SourceDir() / "tests" / "data" / "broken_logs" / name;
}

struct BrokenCase {
  const char* name;
  const char* file;  // relative to the log directory
  int line;
  const char* column;
  const char* message_part;  // a substring of the message
};

void PrintTo(const BrokenCase& c, std::ostream* os) { *os << c.name; }

// Every broken log of tests/data/broken_logs and the error it must give.
const BrokenCase kBrokenCases[] = {
    {"missing_meta", "meta.yaml", 0, "", "required file is missing"},
    {"missing_vio", "vio.csv", 0, "", "required file is missing"},
    {"missing_column", "vio.csv", 1, "qw", "required column is missing"},
    {"non_numeric", "vio.csv", 4, "x", "expected a finite number, got 'abc'"},
    {"nan_value", "uwb.csv", 3, "range_m", "expected a finite number, got 'nan'"},
    {"inf_value", "detections.csv", 2, "z", "expected a finite number, got 'inf'"},
    {"non_integer_id", "vio.csv", 3, "drone", "expected an integer, got '1.5'"},
    {"unknown_drone", "uwb.csv", 4, "to", "unknown drone id 7; meta.yaml lists 0, 1"},
    {"unknown_target", "detections.csv", 3, "target", "unknown drone id -2"},
    {"time_backwards_vio", "vio.csv", 6, "t",
     "time runs backwards for drone 0: 0.05 comes after 0.1 (line 4)"},
    {"time_backwards_groundtruth", "groundtruth.csv", 6, "t",
     "time runs backwards for drone 1: 0.09 comes after 0.1 (line 5)"},
    {"time_backwards_uwb", "uwb.csv", 5, "t",
     "time runs backwards for sender 0: 0.1 comes after 0.25 (line 4)"},
    {"time_backwards_detections", "detections.csv", 4, "t",
     "time runs backwards for observer 0: 0.05 comes after 0.1 (line 2)"},
    {"duplicate_column", "vio.csv", 1, "x", "column named twice in the header (fields 3 and 12)"},
    {"second_header", "uwb.csv", 3, "", "a second header line (the header is on line 1)"},
    {"empty_file", "uwb.csv", 0, "", "file is empty"},
    {"truncated_last_line", "vio.csv", 8, "",
     "expected 12 fields as in the header, got 6 (truncated last line: no final newline)"},
    {"truncated_line", "vio.csv", 5, "",
     "expected 12 fields as in the header, got 7 (truncated line)"},
    {"extra_field", "uwb.csv", 2, "", "expected 7 fields as in the header, got 8"},
    // yaml-cpp reports where it noticed the error: the line after the open bracket.
    {"bad_yaml", "meta.yaml", 6, "", "invalid YAML at column 1: end of sequence flow not found"},
    {"bad_meta_value", "meta.yaml", 5, "antennas.1[1][1]", "expected a finite number, got 'zero'"},
    {"meta_unknown_frame", "meta.yaml", 3, "detection_frame",
     "expected 'yaw_aligned_body' or 'camera', got 'world'"},
    {"meta_missing_drones", "meta.yaml", 1, "drones", "required key is missing"},
    {"meta_future_version", "meta.yaml", 1, "format_version", "unsupported version 99"},
    {"empty_meta", "meta.yaml", 0, "", "file is empty"},
    {"meta_duplicate_key", "meta.yaml", 11, "detection_frame", "key given twice"},
    {"bad_quaternion", "vio.csv", 7, "qx,qy,qz,qw", "quaternion norm is 0.7071"},
    {"negative_range", "uwb.csv", 3, "range_m", "range must be >= 0, got -0.5"},
    {"self_range", "uwb.csv", 3, "to", "a range from drone 1 to itself"},
    {"bad_antenna", "uwb.csv", 2, "from_antenna", "drone 0 has no antenna 1 (meta.yaml lists 1)"},
    {"non_pd_covariance", "detections.csv", 3, "c_xx,c_xy,c_xz,c_yy,c_yz,c_zz",
     "covariance is not positive definite"},
    {"cov_and_sigmas", "detections.csv", 1, "sigma_depth_m", "not both"},
    {"bad_sigma", "detections.csv", 3, "sigma_bearing_rad", "sigma must be > 0, got 0"},
    {"partial_bbox", "detections.csv", 2, "u,v,w,h", "all of u, v, w, h or none"},
    {"camera_frame_no_vio", "detections.csv", 3, "t",
     "no VIO of observer 1 at t = 0.5 to convert the camera frame detection (its VIO spans [0, "
     "0.2])"},
    {"camera_frame_no_camera", "meta.yaml", 3, "detection_frame", "there is no 'camera'"},
    // The probe's cases (issue 16): each passed `check`, then aborted or hung `run`.
    {"vio_huge_coordinate", "vio.csv", 4, "x", "expected a number within ±100000, got '1e300'"},
    {"huge_covariance", "detections.csv", 2, "c_xx,c_xy,c_xz,c_yy,c_yz,c_zz",
     "each axis must be within [1e-06, 100000] m"},
    {"tiny_covariance", "detections.csv", 2, "c_xx,c_xy,c_xz,c_yy,c_yz,c_zz",
     "each axis must be within [1e-06, 100000] m"},
    {"tiny_range_std", "uwb.csv", 2, "std_m", "standard deviation must be in [1e-06, 100000] m"},
    {"huge_lever_arm", "meta.yaml", 5, "antennas.1[0][2]", "expected a number within ±100,"},
    {"huge_timestamp", "vio.csv", 7, "t", "t = 1000000000 is 1e+09 s from the log's median VIO"},
    {"overflowing_timestamp", "uwb.csv", 4, "t", "expected a number within ±1e+10, got '1e300'"},
    {"meta_truncated", "meta.yaml", 0, "detection_frame", "required key is missing"},
    {"meta_frame_typo", "meta.yaml", 3, "detecton_frame", "did you mean 'detection_frame'?"},
    // height.csv is optional, but checked like the other streams when present.
    {"height_negative_range", "height.csv", 4, "range_m", "range must be >= 0, got -0.1"},
    {"height_time_backwards", "height.csv", 5, "t",
     "time runs backwards for drone 0: 0.04 comes after 0.06 (line 4)"},
    {"height_unknown_drone", "height.csv", 3, "drone", "unknown drone id 3; meta.yaml lists 0, 1"},
    {"height_bad_std", "height.csv", 3, "std_m", "standard deviation must be in [1e-06, 100000] m"},
};

class BrokenLogTest : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(BrokenLogTest, ReadLogThrowsTheDocumentedError) {
  const BrokenCase& c = GetParam();
  const fs::path dir = BrokenLog(c.name);
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  try {
    ReadLog(dir);
    FAIL() << "expected a LogError for " << c.name;
  } catch (const LogError& e) {
    const LogIssue& issue = e.issue();
    EXPECT_EQ(issue.file, (dir / c.file).string()) << e.what();
    EXPECT_EQ(issue.line, c.line) << e.what();
    EXPECT_EQ(issue.column, c.column) << e.what();
    EXPECT_NE(issue.message.find(c.message_part), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()), FormatIssue(issue));
  }
}

TEST_P(BrokenLogTest, ValidateLogReportsTheSameErrorFirstOrAmongOthers) {
  const BrokenCase& c = GetParam();
  const fs::path dir = BrokenLog(c.name);
  const ValidationReport report = ValidateLog(dir);
  EXPECT_FALSE(report.ok());
  EXPECT_FALSE(report.summary.has_value());
  bool found = false;
  for (const LogIssue& issue : report.errors) {
    found = found || (issue.file == (dir / c.file).string() && issue.line == c.line &&
                      issue.column == c.column);
  }
  EXPECT_TRUE(found) << c.name;
}

INSTANTIATE_TEST_SUITE_P(AllCases, BrokenLogTest, ::testing::ValuesIn(kBrokenCases),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(BrokenLogTest, EveryCaseDirectoryIsListed) {
  for (const auto& entry : fs::directory_iterator(BrokenLog(""))) {
    if (!entry.is_directory()) continue;
    const std::string name = entry.path().filename().string();
    if (name == "many_errors") continue;  // tested below
    bool listed = false;
    for (const BrokenCase& c : kBrokenCases) listed = listed || name == c.name;
    EXPECT_TRUE(listed) << name << " has no expectation in kBrokenCases";
  }
}

TEST(ValidateLogTest, CollectsErrorsFromAllFiles) {
  const fs::path dir = BrokenLog("many_errors");
  const ValidationReport report = ValidateLog(dir);
  std::vector<std::string> got;
  for (const LogIssue& i : report.errors) got.push_back(FormatIssue(i));
  const std::vector<std::string> want = {
      (dir / "vio.csv").string() + ":3: column 'vz': expected a finite number, got 'x'",
      (dir / "vio.csv").string() + ":5: column 'drone': unknown drone id 9; meta.yaml lists 0, 1",
      (dir / "uwb.csv").string() + ":4: column 'range_m': range must be >= 0, got -2.03",
      (dir / "detections.csv").string() +
          ":2: columns 'c_xx,c_xy,c_xz,c_yy,c_yz,c_zz': covariance is not positive definite",
  };
  EXPECT_EQ(got, want);
  EXPECT_EQ(report.suppressed_errors, 0);
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(ValidateLogTest, CapsErrorsPerFile) {
  const fs::path dir = FreshDir("cap");
  WriteLog(MakeFullLog(), dir);
  std::string vio = "t,drone,x,y,z,qx,qy,qz,qw,vx,vy,vz\n";
  for (int i = 0; i < 30; ++i) vio += "0,0,0,0,0,0,0,0,1,0,0,oops\n";
  WriteText(dir / "vio.csv", vio);
  ValidateOptions options;
  options.max_errors_per_file = 5;
  const ValidationReport report = ValidateLog(dir, options);
  int vio_errors = 0;
  for (const LogIssue& i : report.errors) vio_errors += i.file == (dir / "vio.csv").string();
  EXPECT_EQ(vio_errors, 5);
  EXPECT_EQ(report.suppressed_errors, 25);
  EXPECT_FALSE(report.ok());
}

TEST(ReadLogTest, ColumnOrderIsFreeAndUnknownColumnsWarn) {
  const fs::path dir = FreshDir("column_order");
  WriteLog(MakeFullLog(), dir);
  WriteText(dir / "vio.csv",
            "vz,vy,vx,qw,qz,qy,qx,z,y,x,drone,t,comment\n"
            "6,5,4,1,0,0,0,3,2,1,0,0.5,hello\n"
            "6,5,4,1,0,0,0,3,2,1,1,0.5,\n"
            "6,5,4,1,0,0,0,3,2,1,5,0.5,\n");
  std::vector<LogIssue> warnings;
  ReadOptions options;
  options.on_warning = [&](const LogIssue& w) { warnings.push_back(w); };
  options.load_groundtruth = false;
  SwarmLog log;
  // Detections outside the new VIO span are fine in the yaw-aligned frame.
  ASSERT_NO_THROW(log = ReadLog(dir, options));
  ASSERT_EQ(log.vio.size(), 3u);
  EXPECT_EQ(log.vio[0].t, 0.5);
  EXPECT_EQ(log.vio[0].p, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(log.vio[0].v, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(log.vio[0].q.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_TRUE(log.groundtruth.empty());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].line, 1);
  EXPECT_EQ(warnings[0].column, "comment");
}

TEST(ReadLogTest, UwbAndDetectionsMayBeAbsentOrHeaderOnly) {
  const fs::path dir = FreshDir("no_uwb");
  SwarmLog full = MakeFullLog();
  WriteLog(full, dir);
  fs::remove(dir / "uwb.csv");
  WriteText(dir / "detections.csv", "t,observer,target,x,y,z,sigma_depth_m,sigma_bearing_rad\n");
  SwarmLog log = ReadLog(dir);
  EXPECT_TRUE(log.uwb.empty());
  EXPECT_TRUE(log.detections.empty());
  EXPECT_EQ(log.vio.size(), full.vio.size());
  EXPECT_TRUE(ValidateLog(dir).ok());
}

TEST(ReadLogTest, ToleratesCrlfSpacesBomAndBlankLines) {
  const fs::path dir = FreshDir("crlf");
  WriteLog(MakeFullLog(), dir);
  WriteText(dir / "uwb.csv",
            "\xEF\xBB\xBFt, from, to, range_m\r\n"
            " 0.5 , 0 , 1 , +2.5 \r\n"
            "\r\n"
            "0.6,1,0,2.5e0");  // a complete last line needs no newline
  const SwarmLog log = ReadLog(dir);
  ASSERT_EQ(log.uwb.size(), 2u);
  EXPECT_EQ(log.uwb[0].range_m, 2.5);
  EXPECT_EQ(log.uwb[1].t, 0.6);
  EXPECT_EQ(log.uwb[1].from, 1);
  EXPECT_TRUE(std::isnan(log.uwb[0].std_m));
}

// The probe's case: a log saved with old-Mac line ends. `check` read each
// file as one line with thousands of columns, compared them pairwise (104 s)
// and printed 180 million lines.
TEST(ReadLogTest, CrOnlyLineEndsReadLikeNewlines) {
  const fs::path dir = FreshDir("cr_only");
  const SwarmLog full = MakeFullLog();
  WriteLog(full, dir);
  for (const char* f : {"vio.csv", "uwb.csv", "detections.csv", "groundtruth.csv"}) {
    std::string text = *ReadFileText(dir / f);
    std::replace(text.begin(), text.end(), '\n', '\r');
    WriteText(dir / f, text);
  }
  const ValidationReport report = ValidateLog(dir);
  EXPECT_TRUE(report.ok()) << (report.errors.empty() ? "" : FormatIssue(report.errors[0]));
  const SwarmLog log = ReadLog(dir);
  EXPECT_EQ(log.vio.size(), full.vio.size());
  EXPECT_EQ(log.uwb.size(), full.uwb.size());
  EXPECT_EQ(log.detections.size(), full.detections.size());
}

TEST(ValidateLogTest, AGarbageHeaderGivesCappedReports) {
  const fs::path dir = FreshDir("garbage_header");
  WriteLog(MakeFullLog(), dir);
  // One line of 300k fields, most of them repeated: every one is a duplicate
  // column and an unknown column.
  std::string line = "t,drone,x,y,z,qx,qy,qz,qw,vx,vy,vz";
  for (int i = 0; i < 300000; ++i) line += i % 2 ? ",0" : ",a";
  WriteText(dir / "vio.csv", line);
  // And 5000 distinct unknown columns: a warning each.
  std::string gt = "t,drone,x,y,z,qx,qy,qz,qw";
  for (int i = 0; i < 5000; ++i) gt += ",c" + std::to_string(i);
  WriteText(dir / "groundtruth.csv", gt + "\n");
  const ValidationReport report = ValidateLog(dir);
  EXPECT_FALSE(report.ok());
  EXPECT_LE(report.errors.size(), 20u + 20u);  // vio.csv's cap, and the others' few
  EXPECT_LE(report.warnings.size(), 20u);
  EXPECT_GT(report.suppressed_errors, 299000);
  EXPECT_EQ(report.suppressed_warnings, 5000 - 20);
}

TEST(ReadLogTest, SigmasBecomeLineOfSightCovariance) {
  const fs::path dir = FreshDir("sigmas");
  WriteLog(MakeFullLog(), dir);
  WriteText(dir / "detections.csv",
            "t,observer,target,x,y,z,sigma_depth_m,sigma_bearing_rad\n"
            "0.5,0,1,0,4,0,0.3,0.01\n");
  const SwarmLog log = ReadLog(dir);
  ASSERT_EQ(log.detections.size(), 1u);
  const Eigen::Matrix3d& c = log.detections[0].cov;
  // Line of sight along y: σ_depth² along y, (4 m · 0.01 rad)² across.
  EXPECT_NEAR(c(1, 1), 0.09, 1e-15);
  EXPECT_NEAR(c(0, 0), 0.04 * 0.04, 1e-15);
  EXPECT_NEAR(c(2, 2), 0.04 * 0.04, 1e-15);
  EXPECT_NEAR(c(0, 1), 0.0, 1e-15);
}

TEST(ReadLogTest, StreamsAreSortedByTimeThenId) {
  const fs::path dir = FreshDir("sorting");
  WriteLog(MakeFullLog(), dir);
  // Valid: each drone's own stream is in order, the file as a whole is not.
  WriteText(dir / "vio.csv",
            "t,drone,x,y,z,qx,qy,qz,qw,vx,vy,vz\n"
            "0,1,0,0,0,0,0,0,1,0,0,0\n"
            "1,1,0,0,0,0,0,0,1,0,0,0\n"
            "0,0,0,0,0,0,0,0,1,0,0,0\n"
            "1,0,0,0,0,0,0,0,1,0,0,0\n");
  WriteText(dir / "detections.csv", "t,observer,target,x,y,z,sigma_depth_m,sigma_bearing_rad\n");
  const SwarmLog log = ReadLog(dir);
  ASSERT_EQ(log.vio.size(), 4u);
  EXPECT_EQ(log.vio[0].drone, 0);
  EXPECT_EQ(log.vio[1].drone, 1);
  EXPECT_EQ(log.vio[2].t, 1.0);
  EXPECT_EQ(log.vio[2].drone, 0);
}

TEST(ReadLogTest, NearlyUnitQuaternionsAreNormalized) {
  const fs::path dir = FreshDir("quat_norm");
  WriteLog(MakeFullLog(), dir);
  WriteText(dir / "groundtruth.csv",
            "t,drone,x,y,z,qx,qy,qz,qw\n"
            "0,0,0,0,0,0,0,0.7071,0.7071\n");
  const SwarmLog log = ReadLog(dir);
  ASSERT_EQ(log.groundtruth.size(), 1u);
  EXPECT_NEAR(log.groundtruth[0].q.norm(), 1.0, 1e-15);
}

TEST(ReadLogTest, NotADirectory) {
  const fs::path dir = FreshDir("does_not_exist");
  try {
    ReadLog(dir);
    FAIL();
  } catch (const LogError& e) {
    EXPECT_EQ(e.issue().file, dir.string());
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
}

TEST(ReadLogTest, MetaWarningsForUnknownKeys) {
  const fs::path dir = FreshDir("meta_warn");
  WriteLog(MakeFullLog(), dir);
  std::string meta = *ReadFileText(dir / "meta.yaml");
  meta += "colour: red\n";
  WriteText(dir / "meta.yaml", meta);
  const ValidationReport report = ValidateLog(dir);
  EXPECT_TRUE(report.ok());
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_EQ(report.warnings[0].column, "colour");
  EXPECT_GT(report.warnings[0].line, 1);
  ASSERT_TRUE(report.summary);
}

// An anchor node's rows read like a drone's; an id that is both is refused.
TEST(ReadLogTest, AnchorsAreNodesThatAreNotDrones) {
  const fs::path dir = FreshDir("meta_anchors");
  SwarmLog log = MakeFullLog();
  const DroneId anchor = 7;
  log.meta.anchors = {anchor};
  log.meta.antennas[anchor] = {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-1, 2, 3)};
  VioSample v = log.vio.front();
  v.drone = anchor;
  log.vio.insert(log.vio.begin() + 1, v);
  WriteLog(log, dir);
  const SwarmLog back = ReadLog(dir);
  EXPECT_EQ(back.meta.anchors, (std::vector<DroneId>{anchor}));
  EXPECT_EQ(back.meta.drones, log.meta.drones);
  EXPECT_EQ(back.meta.antennas.at(anchor).size(), 2u);
  EXPECT_EQ(back.vio.size(), log.vio.size());

  std::string meta = *ReadFileText(dir / "meta.yaml");
  const std::string line = "anchors: [7]";
  ASSERT_NE(meta.find(line), std::string::npos) << meta;
  meta.replace(meta.find(line), line.size(), fmt::format("anchors: [{}]", log.meta.drones[0]));
  WriteText(dir / "meta.yaml", meta);
  const ValidationReport report = ValidateLog(dir);
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.errors[0].line, 3);
  EXPECT_NE(report.errors[0].message.find("listed twice"), std::string::npos)
      << FormatIssue(report.errors[0]);
}

}  // namespace
}  // namespace swarmfuse::io
