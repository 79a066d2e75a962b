// Relative poses written to a ROS 1 bag as nav_msgs/Odometry, one topic per
// track (`swarmfuse export --format rosbag`, docs/rosbag.md): evo
// (`evo_ape bag`), rviz and rqt_bag read them.
#ifndef SWARMFUSE_IO_ROSBAG_ODOMETRY_BAG_H_
#define SWARMFUSE_IO_ROSBAG_ODOMETRY_BAG_H_

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/pose4.h"
#include "core/types.h"

namespace swarmfuse::rosbag_io {

struct OdometryPose {
  Time t = 0.0;
  Pose4 pose;
  // Covariance of (x, y, z, yaw), when the estimator gives one
  // (estimator.output_covariance). nullopt: unknown, written as zeros.
  std::optional<Matrix4> covariance;
};

struct OdometryTrack {
  std::string topic;           // e.g. /swarmfuse/drone_0/estimate/drone_1
  std::string frame_id;        // header.frame_id: the frame the pose is in
  std::string child_frame_id;  // the frame whose pose it is
  std::vector<OdometryPose> poses;
};

// pose.covariance of nav_msgs/Odometry (row-major 6×6 over x, y, z, roll,
// pitch, yaw): all zeros when unknown (the common ROS reading of "not
// given"); else the 4×4 in the x, y, z, yaw rows and columns, with roll and
// pitch (not estimated: a 4-DoF state) left at zero.
std::array<double, 36> OdometryPoseCovariance(const std::optional<Matrix4>& covariance);

// Writes every track into a new bag at `path` (under a temporary name,
// renamed when the bag is closed), messages in time order, header.stamp and
// bag time t + stamp_offset_s. The twist and its covariance are zero (the
// estimates carry no velocity). Throws std::runtime_error naming the file;
// std::invalid_argument for a stamp that ROS time cannot hold (≤ 0).
void WriteOdometryBag(const std::filesystem::path& path, const std::vector<OdometryTrack>& tracks,
                      double stamp_offset_s = 0.0);

}  // namespace swarmfuse::rosbag_io

#endif  // SWARMFUSE_IO_ROSBAG_ODOMETRY_BAG_H_
