#include "io/rosbag/odometry_bag.h"

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <unistd.h>

namespace swarmfuse::rosbag_io {
namespace {

namespace fs = std::filesystem;

TEST(OdometryBagTest, CovarianceUnknownIsZeroKnownFillsXyzYaw) {
  const auto none = OdometryPoseCovariance(std::nullopt);
  for (double c : none) EXPECT_EQ(c, 0.0);
  Matrix4 P;
  P << 1, 2, 3, 4, 2, 5, 6, 7, 3, 6, 8, 9, 4, 7, 9, 10;
  const auto c = OdometryPoseCovariance(P);
  EXPECT_EQ(c[0 * 6 + 0], 1);
  EXPECT_EQ(c[1 * 6 + 2], 6);
  EXPECT_EQ(c[5 * 6 + 5], 10);  // yaw
  EXPECT_EQ(c[0 * 6 + 5], 4);
  EXPECT_EQ(c[5 * 6 + 2], 9);
  EXPECT_EQ(c[3 * 6 + 3], 0);  // roll, pitch: not estimated
  EXPECT_EQ(c[4 * 6 + 1], 0);
}

// Written with our writer, read back with the bag library's typed reader.
TEST(OdometryBagTest, TracksReadBackAsOdometry) {
  const fs::path dir =
      fs::temp_directory_path() / ("swarmfuse_odometry_bag_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  OdometryTrack a{
      "/swarmfuse/drone_0/realtime/drone_1", "drone_0/yaw_aligned", "drone_1/yaw_aligned", {}};
  OdometryTrack b{
      "/swarmfuse/drone_0/truth/drone_1", "drone_0/yaw_aligned", "drone_1/yaw_aligned", {}};
  for (int k = 0; k < 100; ++k) {
    a.poses.push_back({0.01 * k, Pose4(k * 0.1, -1, 2, 0.05 * k - 2), std::nullopt});
    b.poses.push_back({0.01 * k + 0.005, Pose4(k * 0.1, -1, 2.5, 0.05 * k - 2), std::nullopt});
  }
  a.poses[3].covariance = Matrix4::Identity() * 0.25;
  const double offset = 1700000000.0;
  WriteOdometryBag(dir / "out.bag", {a, b}, offset);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), {}), 1);  // no temporary left

  rosbag::Bag bag((dir / "out.bag").string(), rosbag::bagmode::Read);
  std::map<std::string, std::vector<nav_msgs::Odometry>> got;
  double last = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    auto o = m.instantiate<nav_msgs::Odometry>();
    ASSERT_TRUE(o);
    EXPECT_EQ(m.getTime(), o->header.stamp);
    EXPECT_GE(m.getTime().toSec(), last);  // in time order across topics
    last = m.getTime().toSec();
    got[m.getTopic()].push_back(*o);
  }
  ASSERT_EQ(got[a.topic].size(), 100u);
  ASSERT_EQ(got[b.topic].size(), 100u);
  for (int k = 0; k < 100; ++k) {
    const nav_msgs::Odometry& o = got[a.topic][k];
    EXPECT_NEAR(o.header.stamp.toSec(), offset + 0.01 * k, 1e-6);
    EXPECT_EQ(o.header.frame_id, "drone_0/yaw_aligned");
    EXPECT_EQ(o.child_frame_id, "drone_1/yaw_aligned");
    EXPECT_EQ(o.pose.pose.position.x, a.poses[k].pose.p().x());
    const Eigen::Quaterniond q(o.pose.pose.orientation.w, o.pose.pose.orientation.x,
                               o.pose.pose.orientation.y, o.pose.pose.orientation.z);
    EXPECT_NEAR(YawFromQuaternion(q), a.poses[k].pose.yaw(), 1e-12);
    EXPECT_EQ(o.pose.covariance[0], k == 3 ? 0.25 : 0.0);
    EXPECT_EQ(o.twist.twist.linear.x, 0.0);
  }
  EXPECT_EQ(got[b.topic][7].pose.pose.position.z, 2.5);
  bag.close();
  EXPECT_THROW(WriteOdometryBag(dir / "bad.bag", {a}, 0.0), std::invalid_argument);  // t = 0
  EXPECT_FALSE(fs::exists(dir / "bad.bag"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace swarmfuse::rosbag_io
