#include "io/rosbag/dynamic_message.h"

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/serialization.h>
#include <sensor_msgs/Range.h>

#include "io/rosbag/testing_messages.h"

namespace swarmfuse::rosbag_io {
namespace {

template <typename M>
std::vector<uint8_t> Serialize(const M& m) {
  std::vector<uint8_t> buf(ros::serialization::serializationLength(m));
  ros::serialization::OStream s(buf.data(), buf.size());
  ros::serialization::serialize(s, m);
  return buf;
}

template <typename M>
MessageSchema SchemaOf() {
  return MessageSchema::Parse(ros::message_traits::DataType<M>::value(),
                              ros::message_traits::Definition<M>::value());
}

// The definition gencpp bakes into nav_msgs/Odometry, decoded field by field
// from bytes that roscpp serialized: the decoder and ROS agree.
TEST(DynamicMessageTest, DecodesOdometryLikeRoscpp) {
  nav_msgs::Odometry m;
  m.header.seq = 7;
  m.header.stamp = ros::Time(1700000000, 123456789);
  m.header.frame_id = "world";
  m.child_frame_id = "drone_0/body";
  m.pose.pose.position.x = 1.5;
  m.pose.pose.position.y = -2.25;
  m.pose.pose.position.z = 1e-3;
  m.pose.pose.orientation.z = std::sin(0.3);
  m.pose.pose.orientation.w = std::cos(0.3);
  for (int i = 0; i < 36; ++i) m.pose.covariance[i] = i * 0.5;
  m.twist.twist.linear.x = 0.75;
  const auto schema = SchemaOf<nav_msgs::Odometry>();
  const auto bytes = Serialize(m);
  const DecodedMessage d = schema.Decode(bytes.data(), bytes.size());
  EXPECT_DOUBLE_EQ(d.Number(schema.NumericLeaf("header.stamp")), 1700000000.123456789);
  EXPECT_EQ(d.Number(schema.NumericLeaf("header.seq")), 7);
  EXPECT_EQ(d.Text(schema.TextLeaf("header.frame_id")), "world");
  EXPECT_EQ(d.Text(schema.TextLeaf("child_frame_id")), "drone_0/body");
  EXPECT_EQ(d.Number(schema.NumericLeaf("pose.pose.position.x")), 1.5);
  EXPECT_EQ(d.Number(schema.NumericLeaf("pose.pose.position.y")), -2.25);
  EXPECT_EQ(d.Number(schema.NumericLeaf("pose.pose.position.z")), 1e-3);
  EXPECT_EQ(d.Number(schema.NumericLeaf("pose.pose.orientation.w")), std::cos(0.3));
  EXPECT_EQ(d.Number(schema.NumericLeaf("pose.covariance[35]")), 17.5);
  EXPECT_EQ(d.Count(schema.NumericLeaf("pose.covariance[]")), 36u);
  EXPECT_EQ(d.Number(schema.NumericLeaf("twist.twist.linear.x")), 0.75);
}

TEST(DynamicMessageTest, Float32AndStringsOfRange) {
  sensor_msgs::Range r;
  r.header.frame_id = "uwb_0";
  r.radiation_type = sensor_msgs::Range::INFRARED;
  r.range = 3.25f;
  r.min_range = 0.1f;
  r.max_range = 40.f;
  const auto schema = SchemaOf<sensor_msgs::Range>();
  const auto bytes = Serialize(r);
  const auto d = schema.Decode(bytes.data(), bytes.size());
  EXPECT_EQ(d.Number(schema.NumericLeaf("range")), 3.25);
  EXPECT_EQ(d.Number(schema.NumericLeaf("max_range")), 40.0);
  EXPECT_EQ(d.Number(schema.NumericLeaf("radiation_type")), 1);
  EXPECT_EQ(d.Text(schema.TextLeaf("header.frame_id")), "uwb_0");
}

// Arrays of nested messages, an unqualified type resolved in the message's
// own package, a constant (not serialized) and a comment.
TEST(DynamicMessageTest, ArraysOfNestedMessages) {
  swarmfuse_msgs::NodeFrame f;
  f.id = 4;
  for (int i = 0; i < 3; ++i) f.nodes.push_back({static_cast<uint8_t>(i), 1.5f * i, -80.f});
  const auto schema = SchemaOf<swarmfuse_msgs::NodeFrame>();
  const auto bytes = Serialize(f);
  const auto d = schema.Decode(bytes.data(), bytes.size());
  const auto dis = schema.NumericLeaf("nodes[].dis");
  ASSERT_EQ(d.Count(dis), 3u);
  EXPECT_EQ(d.NumberAt(dis, 2), 3.0);
  EXPECT_EQ(d.Number(schema.NumericLeaf("nodes[1].id")), 1);
  EXPECT_EQ(d.Number(schema.NumericLeaf("id")), 4);
  const std::vector<std::string> leaves = schema.LeafPaths();
  EXPECT_EQ(leaves, (std::vector<std::string>{"header.seq", "header.stamp", "header.frame_id", "id",
                                              "nodes[].id", "nodes[].dis", "nodes[].fp_rssi"}));
  f.nodes.clear();
  const auto empty = Serialize(f);
  const auto e = schema.Decode(empty.data(), empty.size());
  EXPECT_EQ(e.Count(dis), 0u);
  EXPECT_THROW(e.Number(schema.NumericLeaf("nodes[0].dis")), MessageError);
}

TEST(DynamicMessageTest, FixedArraysTimeDurationAndIntegers) {
  const auto schema = MessageSchema::Parse(
      "pkg/T",
      "int16 a\nuint64 b\nfloat64[3] v\nduration d\nbool ok\nstring s=not # a field\n"
      "int8 C = -1\nchar c\n");
  std::vector<uint8_t> b;
  auto put = [&](const void* p, size_t n) {
    b.insert(b.end(), static_cast<const uint8_t*>(p), static_cast<const uint8_t*>(p) + n);
  };
  const int16_t a = -3;
  const uint64_t u = 1ull << 40;
  const double v[3] = {1, 2, 3};
  const int32_t ds = -2, dn = 500000000;
  const uint8_t ok = 1, c = 'x';
  put(&a, 2), put(&u, 8), put(v, 24), put(&ds, 4), put(&dn, 4), put(&ok, 1), put(&c, 1);
  const auto d = schema.Decode(b.data(), b.size());
  EXPECT_EQ(d.Number(schema.NumericLeaf("a")), -3);
  EXPECT_EQ(d.Number(schema.NumericLeaf("b")), static_cast<double>(1ull << 40));
  EXPECT_EQ(d.Number(schema.NumericLeaf("v[2]")), 3);
  EXPECT_DOUBLE_EQ(d.Number(schema.NumericLeaf("d")), -1.5);
  EXPECT_EQ(d.Number(schema.NumericLeaf("ok")), 1);
  EXPECT_EQ(d.Number(schema.NumericLeaf("c")), 'x');
  EXPECT_THROW(d.Number(schema.NumericLeaf("v[]")), MessageError);  // three values, not one
  EXPECT_THROW(schema.Decode(b.data(), b.size() - 1), MessageError);
  b.push_back(0);
  EXPECT_THROW(schema.Decode(b.data(), b.size()), MessageError);  // a byte too many
}

TEST(DynamicMessageTest, ErrorsNameTheProblem) {
  auto message = [](auto f) {
    try {
      f();
    } catch (const MessageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { MessageSchema::Parse("p/T", "Other x\n"); }).find("p/Other"),
            std::string::npos);
  EXPECT_NE(message([] { MessageSchema::Parse("p/T", "float64 1x\n"); }).find("line 1"),
            std::string::npos);
  EXPECT_NE(message([] { MessageSchema::Parse("T", "float64 x\n"); }).find("pkg/Type"),
            std::string::npos);
  const auto s = MessageSchema::Parse("p/T", "float64 x\nstring name\n");
  const std::string missing = message([&] { s.NumericLeaf("y"); });
  EXPECT_NE(missing.find("no field 'y'"), std::string::npos);
  EXPECT_NE(missing.find("x, name"), std::string::npos);  // lists what there is
  EXPECT_NE(message([&] { s.NumericLeaf("name"); }).find("a string"), std::string::npos);
  // A variable array whose count exceeds the bytes left: refused, not allocated.
  const auto arr = MessageSchema::Parse("p/A", "float64[] v\n");
  const uint32_t huge = 0xffffffffu;
  std::vector<uint8_t> b(reinterpret_cast<const uint8_t*>(&huge),
                         reinterpret_cast<const uint8_t*>(&huge) + 4);
  EXPECT_NE(message([&] { arr.Decode(b.data(), b.size()); }).find("ends inside field 'v'"),
            std::string::npos);
}

}  // namespace
}  // namespace swarmfuse::rosbag_io
