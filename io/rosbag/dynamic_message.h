// ROS 1 messages read by name from their definition, without generated code:
// the definition a bag stores with every connection ("message_definition",
// the .msg text followed by "MSG: pkg/Type" sections for the types it uses)
// is parsed into a schema, and each serialized message is decoded into the
// values of its leaf fields. This is how `import rosbag` reads a custom range
// or detection message whose package is not installed, and how it reads the
// standard ones (nav_msgs/Odometry, …) too, so that one path is tested.
//
// Field paths name leaves with dots and array brackets:
//   "header.stamp", "pose.pose.position.x", "ranges[]" (every element),
//   "ranges[2]", "nodes[].dis" (field dis of every element of nodes).
// time and duration leaves read as seconds (secs + 1e-9·nsecs).
//
// The ROS 1 serialization: little-endian primitives, bool and char as one
// byte, string as uint32 length + bytes, T[] as uint32 count + elements,
// T[N] as N elements, nested messages inline, constants not serialized.
#ifndef SWARMFUSE_IO_ROSBAG_DYNAMIC_MESSAGE_H_
#define SWARMFUSE_IO_ROSBAG_DYNAMIC_MESSAGE_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace swarmfuse::rosbag_io {

// A definition that does not parse, or a message that does not decode.
class MessageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class DecodedMessage;

class MessageSchema {
 public:
  // `type` is the full name ("nav_msgs/Odometry"); `definition` the
  // connection header's message_definition. Throws MessageError naming the
  // type and the line.
  static MessageSchema Parse(const std::string& type, std::string_view definition);

  const std::string& type() const { return type_; }

  // A leaf's index for DecodedMessage, with the element index when the path
  // ends in "[N]" (else -1). Throws MessageError listing the leaves when the
  // path names no numeric leaf (strings are not numbers: see TextLeaf).
  struct LeafRef {
    int leaf = -1;
    int index = -1;
  };
  LeafRef NumericLeaf(std::string_view path) const;
  LeafRef TextLeaf(std::string_view path) const;
  bool HasLeaf(std::string_view path) const;

  // Every leaf path, in definition order ("nodes[].dis", ...).
  std::vector<std::string> LeafPaths() const;

  // Throws MessageError when the bytes do not hold one message of this type.
  DecodedMessage Decode(const uint8_t* data, size_t size) const;

  // Implementation types, public for the .cc file's helpers.
  enum class Kind {
    kBool,
    kI8,
    kU8,
    kI16,
    kU16,
    kI32,
    kU32,
    kI64,
    kU64,
    kF32,
    kF64,
    kString,
    kTime,
    kDuration,
    kMessage
  };
  struct Node {
    std::string name;
    Kind kind = Kind::kMessage;
    int array = kNotArray;  // kNotArray, kVariable, or a fixed length ≥ 0
    int leaf = -1;          // index of a leaf; -1 for a message node
    std::vector<Node> children;
  };
  static constexpr int kNotArray = -2, kVariable = -1;

 private:
  struct Leaf {
    std::string path;  // with "[]" for arrays
    Kind kind;
  };
  LeafRef Find(std::string_view path, bool text) const;

  std::string type_;
  Node root_;
  std::vector<Leaf> leaves_;
  friend class SchemaBuilder;
};

// The leaf values of one message. A leaf inside arrays holds one value per
// element, in serialization order.
class DecodedMessage {
 public:
  // Throws MessageError when the element is missing (an empty array, or an
  // index past its end).
  double Number(const MessageSchema::LeafRef& ref) const;
  const std::string& Text(const MessageSchema::LeafRef& ref) const;
  // Elements of a leaf (1 outside arrays).
  size_t Count(const MessageSchema::LeafRef& ref) const;
  // The value at element i (for "a[].b" paths).
  double NumberAt(const MessageSchema::LeafRef& ref, size_t i) const;

 private:
  friend class MessageDecoder;
  std::vector<std::vector<double>> numbers_;
  std::vector<std::vector<std::string>> texts_;
};

}  // namespace swarmfuse::rosbag_io

#endif  // SWARMFUSE_IO_ROSBAG_DYNAMIC_MESSAGE_H_
