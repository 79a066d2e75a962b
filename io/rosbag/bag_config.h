// topics.yaml of `swarmfuse import rosbag` (docs/rosbag.md): which topics of
// a bag become which stream of the log, and how their fields map.
//
//   vio:          [{topic: /drone0/odometry, drone: 0}, ...]   nav_msgs/Odometry
//   groundtruth:  [{topic: /mocap/drone0/pose, drone: 0}, ...] geometry_msgs/PoseStamped
//   ranges:       [{topic: /uwb/0_1, from: 0, to: 1}, ...]     sensor_msgs/Range
//   detections:   [{topic: /drone0/seen, observer: 0, target: 1,
//                   sigma_depth_m: 0.1, sigma_bearing_rad: 0.02}] geometry_msgs/PointStamped
//   meta: meta.yaml        optional, a log meta.yaml (antennas, camera, noise, ...)
//   keep_stamps: false     true: t = the message stamp; false: minus the earliest
//
// Every other key of a topic entry is a *role* of that stream (drone, x, qw,
// range, from, ...): a number is a constant, a string a field path of the
// message (dynamic_message.h), "bag" for `stamp` the bag's receive time.
// Roles left out take the standard type's field, so a custom message works
// by naming its fields (docs/rosbag.md lists the roles and defaults).
#ifndef SWARMFUSE_IO_ROSBAG_BAG_CONFIG_H_
#define SWARMFUSE_IO_ROSBAG_BAG_CONFIG_H_

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/swarm_log.h"

namespace swarmfuse::rosbag_io {

enum class Stream { kVio, kGroundTruth, kRange, kDetection };
const char* StreamKey(Stream s);  // "vio", "groundtruth", "ranges", "detections"

// A role's source: a constant or a field path ("bag": the receive time).
struct RoleSource {
  std::optional<double> constant;
  std::string path;
};

struct TopicEntry {
  Stream stream = Stream::kVio;
  std::string topic;
  std::string where;  // "topics.yaml:7: ranges[1]", for messages
  std::map<std::string, RoleSource> roles;
  bool twist_in_child = true;  // vio: nav_msgs' convention (twist_frame: child)
};

struct BagConfig {
  std::vector<TopicEntry> topics;
  std::optional<LogMeta> meta;  // from `meta:`
  bool keep_stamps = false;
};

// The roles each stream knows, in the order of docs/rosbag.md; `required`
// roles must come from a constant, a path or the type's default.
struct RoleInfo {
  const char* name;
  bool required;
};
const std::vector<RoleInfo>& RolesOf(Stream s);

// Default field paths of the standard types for a stream's roles, empty
// when the type has none.
std::map<std::string, std::string> DefaultPaths(Stream s, const std::string& type);

// Throws io::LogError naming the file, line and key.
BagConfig ReadBagConfig(const std::filesystem::path& file);
BagConfig ParseBagConfig(const std::string& text, const std::string& file_name,
                         const std::filesystem::path& base_dir);

}  // namespace swarmfuse::rosbag_io

#endif  // SWARMFUSE_IO_ROSBAG_BAG_CONFIG_H_
