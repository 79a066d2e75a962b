// `swarmfuse import rosbag`: a ROS 1 bag → a swarm log (docs/rosbag.md).
// The topics.yaml (bag_config.h) names the topics; every message is decoded
// from the definition stored in the bag (dynamic_message.h), so the message
// packages need not be installed and a custom range or detection message
// reads as well as nav_msgs/Odometry.
#ifndef SWARMFUSE_IO_ROSBAG_ROSBAG_IMPORTER_H_
#define SWARMFUSE_IO_ROSBAG_ROSBAG_IMPORTER_H_

#include <filesystem>

#include "io/importers/import_report.h"

namespace swarmfuse::rosbag_io {

struct RosbagImportOptions {
  std::filesystem::path bag;
  std::filesystem::path config;  // topics.yaml
  double max_duration_s = 0.0;   // 0: all
  importers::ProgressFn progress;
};

// Throws io::LogError naming the config file and entry, or the bag, with
// what is wrong (a missing topic, a type without a needed field, ...).
importers::ImportResult ImportRosbag(const RosbagImportOptions& options);

}  // namespace swarmfuse::rosbag_io

#endif  // SWARMFUSE_IO_ROSBAG_ROSBAG_IMPORTER_H_
