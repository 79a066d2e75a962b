#include "io/rosbag/bag_config.h"

#include <gtest/gtest.h>

#include "io/log_error.h"

namespace swarmfuse::rosbag_io {
namespace {

BagConfig Parse(const std::string& text) { return ParseBagConfig(text, "topics.yaml", "."); }

io::LogIssue IssueOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const io::LogError& e) {
    return e.issue();
  }
  return {};
}

TEST(BagConfigTest, ConstantsFieldPathsAndOptions) {
  const BagConfig c = Parse(
      "vio:\n"
      "  - {topic: /d0/odom, drone: 0, twist_frame: parent}\n"
      "ranges:\n"
      "  - topic: /uwb\n"
      "    from: id\n"
      "    to: nodes[].id\n"
      "    range: nodes[].dis\n"
      "    stamp: bag\n"
      "keep_stamps: true\n");
  ASSERT_EQ(c.topics.size(), 2u);
  EXPECT_TRUE(c.keep_stamps);
  const TopicEntry& v = c.topics[0];
  EXPECT_EQ(v.stream, Stream::kVio);
  EXPECT_EQ(v.topic, "/d0/odom");
  EXPECT_FALSE(v.twist_in_child);
  EXPECT_EQ(*v.roles.at("drone").constant, 0.0);
  const TopicEntry& r = c.topics[1];
  EXPECT_EQ(r.stream, Stream::kRange);
  EXPECT_EQ(r.roles.at("to").path, "nodes[].id");
  EXPECT_EQ(r.roles.at("stamp").path, "bag");
  EXPECT_EQ(r.where, "topics.yaml:4: ranges[0]");
}

TEST(BagConfigTest, ErrorsNameLineAndKey) {
  auto i = IssueOf("vio:\n  - {topic: /a, drone: 0}\nrange:\n  - {topic: /u}\n");
  EXPECT_EQ(i.line, 3);
  EXPECT_EQ(i.column, "range");
  i = IssueOf("vio:\n  - {topic: /a, drone: 0, colour: red}\n");
  EXPECT_EQ(i.line, 2);
  EXPECT_EQ(i.column, "vio[0].colour");
  EXPECT_NE(i.message.find("qw"), std::string::npos);  // lists the roles
  i = IssueOf("vio:\n  - {drone: 0}\n");
  EXPECT_EQ(i.column, "vio[0].topic");
  i = IssueOf("groundtruth:\n  - {topic: /gt, drone: 0}\n");
  EXPECT_NE(i.message.find("VIO"), std::string::npos);
  i = IssueOf("vio:\n  - {topic: /a, drone: 0, twist_frame: body}\n");
  EXPECT_EQ(i.column, "vio[0].twist_frame");
  i = IssueOf("vio: [\n");
  EXPECT_EQ(i.file, "topics.yaml");
  i = IssueOf("vio:\n  - {topic: /a, drone: 0}\nmeta: /nonexistent/meta.yaml\n");
  EXPECT_EQ(i.column, "meta");
}

TEST(BagConfigTest, DefaultsOfTheStandardTypes) {
  EXPECT_EQ(DefaultPaths(Stream::kVio, "nav_msgs/Odometry").at("vx"), "twist.twist.linear.x");
  EXPECT_EQ(DefaultPaths(Stream::kGroundTruth, "nav_msgs/Odometry").count("vx"), 0u);
  EXPECT_EQ(DefaultPaths(Stream::kGroundTruth, "geometry_msgs/PoseStamped").at("qw"),
            "pose.orientation.w");
  EXPECT_EQ(DefaultPaths(Stream::kGroundTruth, "geometry_msgs/TransformStamped").at("x"),
            "transform.translation.x");
  EXPECT_EQ(DefaultPaths(Stream::kRange, "sensor_msgs/Range").at("range"), "range");
  EXPECT_EQ(DefaultPaths(Stream::kDetection, "geometry_msgs/PointStamped").at("z"), "point.z");
  EXPECT_TRUE(DefaultPaths(Stream::kRange, "my_msgs/Uwb").empty());
}

}  // namespace
}  // namespace swarmfuse::rosbag_io
