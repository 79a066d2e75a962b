// Custom ROS 1 messages for the rosbag tests, declared by hand the way gencpp
// would, so that a test can write them with the bag library although no
// package defines them. The importer reads them from the definition stored
// in the bag, as it would a real custom message.
//
// swarmfuse_msgs/UwbRange (the custom range message of docs/rosbag.md):
//   Header header
//   uint8 from_id
//   uint8 to_id
//   float32 range   # m
//   float32 std     # m, 0 = unknown
// swarmfuse_msgs/NodeFrame (a LinkTrack-like frame: one message, many ranges):
//   Header header
//   uint8 id
//   Node[] nodes     # Node: uint8 id, float32 dis, float32 fp_rssi
#ifndef SWARMFUSE_IO_ROSBAG_TESTING_MESSAGES_H_
#define SWARMFUSE_IO_ROSBAG_TESTING_MESSAGES_H_

#include <ros/serialization.h>
#include <std_msgs/Header.h>

#include <string>
#include <vector>

namespace swarmfuse_msgs {

struct UwbRange {
  std_msgs::Header header;
  uint8_t from_id = 0, to_id = 0;
  float range = 0, std = 0;
};

struct Node {
  uint8_t id = 0;
  float dis = 0, fp_rssi = 0;
};

struct NodeFrame {
  std_msgs::Header header;
  uint8_t id = 0;
  std::vector<Node> nodes;
};

inline std::string HeaderDefinition() {
  return std::string(80, '=') + "\nMSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n";
}

}  // namespace swarmfuse_msgs

namespace ros {
namespace message_traits {

#define SWARMFUSE_TEST_MESSAGE(T, NAME, MD5, DEF)          \
  template <>                                              \
  struct IsMessage<T> : TrueType {};                       \
  template <>                                              \
  struct MD5Sum<T> {                                       \
    static const char* value() { return MD5; }             \
    static const char* value(const T&) { return value(); } \
  };                                                       \
  template <>                                              \
  struct DataType<T> {                                     \
    static const char* value() { return NAME; }            \
    static const char* value(const T&) { return value(); } \
  };                                                       \
  template <>                                              \
  struct Definition<T> {                                   \
    static const char* value() {                           \
      static const std::string d = std::string(DEF);       \
      return d.c_str();                                    \
    }                                                      \
    static const char* value(const T&) { return value(); } \
  };

SWARMFUSE_TEST_MESSAGE(swarmfuse_msgs::UwbRange, "swarmfuse_msgs/UwbRange",
                       "a1b2c3d4e5f60718293a4b5c6d7e8f90",
                       "# one two-way UWB range\nHeader header\nuint8 from_id\nuint8 to_id\n"
                       "float32 range   # m\nfloat32 std     # m, 0 = unknown\n" +
                           swarmfuse_msgs::HeaderDefinition())
SWARMFUSE_TEST_MESSAGE(swarmfuse_msgs::NodeFrame, "swarmfuse_msgs/NodeFrame",
                       "0f1e2d3c4b5a69788796a5b4c3d2e1f0",
                       "Header header\nuint8 id\nuint8 ROLE_TAG=1  # a constant\nNode[] nodes\n" +
                           swarmfuse_msgs::HeaderDefinition() + std::string(80, '=') +
                           "\nMSG: swarmfuse_msgs/Node\nuint8 id\nfloat32 dis\nfloat32 fp_rssi\n")
#undef SWARMFUSE_TEST_MESSAGE

}  // namespace message_traits

namespace serialization {

template <>
struct Serializer<swarmfuse_msgs::UwbRange> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.header);
    stream.next(m.from_id);
    stream.next(m.to_id);
    stream.next(m.range);
    stream.next(m.std);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};

template <>
struct Serializer<swarmfuse_msgs::Node> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.id);
    stream.next(m.dis);
    stream.next(m.fp_rssi);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};

template <>
struct Serializer<swarmfuse_msgs::NodeFrame> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.header);
    stream.next(m.id);
    stream.next(m.nodes);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};

}  // namespace serialization
}  // namespace ros

#endif  // SWARMFUSE_IO_ROSBAG_TESTING_MESSAGES_H_
