#include "io/rosbag/rosbag_importer.h"

#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Range.h>
#include <std_msgs/String.h>
#include <unistd.h>

#include <fstream>

#include "core/pose4.h"
#include "io/log_error.h"
#include "io/log_reader.h"
#include "io/log_writer.h"
#include "io/rosbag/testing_messages.h"

namespace swarmfuse::rosbag_io {
namespace {

namespace fs = std::filesystem;

constexpr double kT0 = 1700000000.25;  // bag stamps are Unix times

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("swarmfuse_rosbag_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Drone d at time t (s since kT0): circles, heading along the tangent.
Eigen::Vector3d Position(int d, double t) {
  return {2.0 * d + std::cos(0.5 * t), std::sin(0.5 * t), 1.0 + 0.2 * d};
}
double Yaw(double t) { return 0.5 * t + M_PI / 2; }
Eigen::Vector3d Velocity(double t) {
  return {-0.5 * std::sin(0.5 * t), 0.5 * std::cos(0.5 * t), 0};
}

ros::Time Stamp(double t) { return ros::Time(kT0 + t); }

void WriteOdometry(rosbag::Bag& bag, int d, double t) {
  nav_msgs::Odometry m;
  m.header.stamp = Stamp(t);
  m.header.frame_id = "world";
  const Eigen::Vector3d p = Position(d, t);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(Yaw(t), Eigen::Vector3d::UnitZ()));
  m.pose.pose.position.x = p.x(), m.pose.pose.position.y = p.y(), m.pose.pose.position.z = p.z();
  m.pose.pose.orientation.x = q.x(), m.pose.pose.orientation.y = q.y();
  m.pose.pose.orientation.z = q.z(), m.pose.pose.orientation.w = q.w();
  const Eigen::Vector3d v_body = q.inverse() * Velocity(t);  // nav_msgs: twist in the child frame
  m.twist.twist.linear.x = v_body.x(), m.twist.twist.linear.y = v_body.y();
  m.twist.twist.linear.z = v_body.z();
  bag.write("/d" + std::to_string(d) + "/odom", Stamp(t), m);
}

void WriteRanges(rosbag::Bag& bag, double t, int k) {
  const float dist = static_cast<float>((Position(0, t) - Position(1, t)).norm());
  sensor_msgs::Range r;
  r.header.stamp = Stamp(t);
  r.min_range = 0.1f;
  r.max_range = 30.f;
  r.range = k == 3 ? 45.f : k == 4 ? std::numeric_limits<float>::infinity() : dist;
  bag.write("/uwb/0_1", Stamp(t), r);
  swarmfuse_msgs::UwbRange c;
  c.header.stamp = Stamp(t + 0.001);
  c.from_id = 1, c.to_id = 0, c.range = dist, c.std = 0.1f;
  bag.write("/uwb/custom", Stamp(t), c);
  swarmfuse_msgs::NodeFrame f;
  f.header.stamp = Stamp(t + 0.002);
  f.id = 0;
  f.nodes = {{1, dist, -80.f}};
  bag.write("/uwb/frame", Stamp(t), f);
}

// Every stream, standard and custom messages, and a topic to leave alone.
void WriteTestBag(const fs::path& path) {
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  for (int k = 0; k <= 500; ++k) {
    const double t = 0.02 * k;
    for (int d = 0; d < 2; ++d) WriteOdometry(bag, d, t);
    for (int d = 0; d < 2; ++d) {
      geometry_msgs::PoseStamped g;
      g.header.stamp = Stamp(t);
      const Eigen::Vector3d p = Position(d, t);
      g.pose.position.x = p.x(), g.pose.position.y = p.y(), g.pose.position.z = p.z();
      g.pose.orientation.z = std::sin(0.5 * Yaw(t)), g.pose.orientation.w = std::cos(0.5 * Yaw(t));
      bag.write("/mocap/d" + std::to_string(d), Stamp(t), g);
    }
    if (k % 5 == 0 && k > 0) WriteRanges(bag, t, k / 5);
    if (k % 10 == 0 && k > 0) {
      geometry_msgs::PointStamped s;
      s.header.stamp = Stamp(t);
      const Eigen::Vector3d rel =
          Eigen::AngleAxisd(-Yaw(t), Eigen::Vector3d::UnitZ()) * (Position(1, t) - Position(0, t));
      s.point.x = rel.x(), s.point.y = rel.y(), s.point.z = rel.z();
      bag.write("/d0/seen", Stamp(t), s);
    }
    std_msgs::String other;
    other.data = "not imported";
    bag.write("/ignored", Stamp(t), other);
  }
  bag.close();
}

constexpr const char* kConfig = R"(# the example of docs/rosbag.md, shortened
vio:
  - {topic: /d0/odom, drone: 0}
  - {topic: /d1/odom, drone: 1}
groundtruth:
  - {topic: /mocap/d0, drone: 0}
  - {topic: /mocap/d1, drone: 1}
ranges:
  - {topic: /uwb/0_1, from: 0, to: 1}
  - {topic: /uwb/custom, from: from_id, to: to_id, range: range, std: std}
  - {topic: /uwb/frame, from: id, to: "nodes[].id", range: "nodes[].dis"}
detections:
  - {topic: /d0/seen, observer: 0, target: 1, sigma_depth_m: 0.1, sigma_bearing_rad: 0.02}
)";

void WriteFile(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(RosbagImportTest, EveryStreamFromStandardAndCustomMessages) {
  const fs::path dir = FreshDir("import");
  WriteTestBag(dir / "flight.bag");
  WriteFile(dir / "topics.yaml", kConfig);
  const auto result = ImportRosbag({dir / "flight.bag", dir / "topics.yaml", 0.0, {}});
  const SwarmLog& log = result.log;
  EXPECT_EQ(log.meta.drones, (std::vector<DroneId>{0, 1}));
  ASSERT_EQ(log.vio.size(), 1002u);
  ASSERT_EQ(log.groundtruth.size(), 1002u);
  EXPECT_EQ(log.vio.front().t, 0.0);  // time origin: the earliest stamp
  EXPECT_EQ(log.meta.provenance.kind, "imported");
  EXPECT_EQ(log.meta.provenance.sequence, "flight.bag");
  for (const VioSample& v : log.vio) {
    EXPECT_LT((v.p - Position(v.drone, v.t)).norm(), 1e-6);
    EXPECT_LT((v.v - Velocity(v.t)).norm(), 1e-6);  // rotated out of the body frame
    EXPECT_NEAR(YawFromQuaternion(v.q), WrapAngle(Yaw(v.t)), 1e-6);
  }
  // 100 ranges per topic; two of the sensor_msgs/Range ones are invalid.
  ASSERT_EQ(log.uwb.size(), 298u);
  size_t custom = 0;
  for (const UwbRange& r : log.uwb) {
    const double truth = (Position(0, r.t) - Position(1, r.t)).norm();
    EXPECT_NEAR(r.range_m, truth, 1e-3) << r.t;  // stamps differ by ≤ 2 ms
    if (r.from == 1) {
      ++custom;
      EXPECT_EQ(r.to, 0);
      EXPECT_NEAR(r.std_m, 0.1, 1e-7);
    } else {
      EXPECT_TRUE(std::isnan(r.std_m));
    }
  }
  EXPECT_EQ(custom, 100u);
  ASSERT_EQ(log.detections.size(), 50u);
  EXPECT_EQ(log.detections[0].observer, 0);
  EXPECT_EQ(log.detections[0].target, 1);
  EXPECT_GT(log.detections[0].cov(0, 0), 0);
  bool dropped_reported = false;
  for (const auto& s : result.report.streams) {
    for (const auto& [why, n] : s.dropped) {
      dropped_reported |= why.find("/uwb/0_1") != std::string::npos && n == 2;
    }
  }
  EXPECT_TRUE(dropped_reported);
  // The log writes and reads back and passes validation.
  io::WriteLog(log, dir / "log");
  EXPECT_TRUE(io::ValidateLog(dir / "log").ok());
  const SwarmLog back = io::ReadLog(dir / "log");
  EXPECT_EQ(back.uwb.size(), log.uwb.size());
  EXPECT_EQ(back.detections.size(), log.detections.size());
  fs::remove_all(dir);
}

std::string ImportError(const fs::path& dir, const std::string& config) {
  WriteFile(dir / "topics.yaml", config);
  try {
    ImportRosbag({dir / "flight.bag", dir / "topics.yaml", 0.0, {}});
  } catch (const io::LogError& e) {
    return e.what();
  }
  return "no error";
}

TEST(RosbagImportTest, ErrorsNameTheEntryAndWhatIsMissing) {
  const fs::path dir = FreshDir("errors");
  WriteTestBag(dir / "flight.bag");
  std::string e = ImportError(dir, "vio:\n  - {topic: /d9/odom, drone: 0}\n");
  EXPECT_NE(e.find("topics.yaml:2: vio[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("/d0/odom"), std::string::npos) << e;  // lists the bag's topics
  e = ImportError(dir,
                  "vio:\n  - {topic: /d0/odom, drone: 0}\n"
                  "ranges:\n  - {topic: /uwb/custom, from: from_id, to: to_id}\n");
  EXPECT_NE(e.find("nothing gives 'range'"), std::string::npos) << e;
  EXPECT_NE(e.find("swarmfuse_msgs/UwbRange"), std::string::npos) << e;
  EXPECT_NE(e.find("from_id, to_id, range, std"), std::string::npos) << e;  // its fields
  e = ImportError(dir,
                  "vio:\n  - {topic: /d0/odom, drone: 0}\n"
                  "ranges:\n  - {topic: /uwb/custom, from: from_id, to: to, range: range}\n");
  EXPECT_NE(e.find("no field 'to'"), std::string::npos) << e;
  e = ImportError(dir, "vio:\n  - {topic: /ignored, drone: 0}\n");
  EXPECT_NE(e.find("nothing gives 'stamp'"), std::string::npos) << e;  // std_msgs/String
  WriteFile(dir / "topics.yaml", kConfig);
  try {
    ImportRosbag({dir / "missing.bag", dir / "topics.yaml", 0.0, {}});
    ADD_FAILURE() << "no error for a missing bag";
  } catch (const io::LogError& err) {
    EXPECT_NE(std::string(err.what()).find("missing.bag"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(RosbagImportTest, KeepStampsBagTimeAndDuration) {
  const fs::path dir = FreshDir("stamps");
  WriteTestBag(dir / "flight.bag");
  WriteFile(dir / "topics.yaml",
            "keep_stamps: true\nvio:\n  - {topic: /d0/odom, drone: 0, stamp: bag}\n");
  auto r = ImportRosbag({dir / "flight.bag", dir / "topics.yaml", 2.0, {}});
  ASSERT_FALSE(r.log.vio.empty());
  EXPECT_NEAR(r.log.vio.front().t, kT0, 1e-6);
  EXPECT_NEAR(r.log.vio.back().t, kT0 + 2.0, 0.021);  // the last VIO within 2 s
  fs::remove_all(dir);
}

}  // namespace
}  // namespace swarmfuse::rosbag_io
