#include "io/rosbag/odometry_bag.h"

#include <fmt/format.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

namespace swarmfuse::rosbag_io {
namespace fs = std::filesystem;

std::array<double, 36> OdometryPoseCovariance(const std::optional<Matrix4>& covariance) {
  std::array<double, 36> c{};
  if (!covariance) return c;
  constexpr int kSlot[4] = {0, 1, 2, 5};  // x, y, z, yaw in (x, y, z, roll, pitch, yaw)
  for (int r = 0; r < 4; ++r) {
    for (int k = 0; k < 4; ++k) c[kSlot[r] * 6 + kSlot[k]] = (*covariance)(r, k);
  }
  return c;
}

namespace {

nav_msgs::Odometry ToMessage(const OdometryTrack& track, const OdometryPose& p,
                             const ros::Time& stamp) {
  nav_msgs::Odometry m;
  m.header.stamp = stamp;
  m.header.frame_id = track.frame_id;
  m.child_frame_id = track.child_frame_id;
  m.pose.pose.position.x = p.pose.p().x();
  m.pose.pose.position.y = p.pose.p().y();
  m.pose.pose.position.z = p.pose.p().z();
  // A rotation about +z by yaw: (0, 0, sin ψ/2, cos ψ/2).
  m.pose.pose.orientation.z = std::sin(0.5 * p.pose.yaw());
  m.pose.pose.orientation.w = std::cos(0.5 * p.pose.yaw());
  const auto cov = OdometryPoseCovariance(p.covariance);
  std::copy(cov.begin(), cov.end(), m.pose.covariance.begin());
  return m;
}

ros::Time RosTime(double t) {
  // ROS time is unsigned seconds and nanoseconds; rosbag refuses 0.
  if (!std::isfinite(t) || t < 1e-9 || t > 4.29e9) {
    throw std::invalid_argument(
        fmt::format("stamp {} s cannot be a ROS time (> 0 needed: use a stamp offset)", t));
  }
  return ros::Time(t);
}

}  // namespace

void WriteOdometryBag(const fs::path& path, const std::vector<OdometryTrack>& tracks,
                      double stamp_offset_s) {
  std::vector<std::tuple<double, size_t, size_t>> order;  // (t, track, pose)
  for (size_t k = 0; k < tracks.size(); ++k) {
    for (size_t i = 0; i < tracks[k].poses.size(); ++i) {
      order.emplace_back(tracks[k].poses[i].t + stamp_offset_s, k, i);
    }
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
  for (const auto& o : order) RosTime(std::get<0>(o));  // before creating anything
  const fs::path tmp =
      path.parent_path() / fmt::format("{}.tmp-{}", path.filename().string(), ::getpid());
  try {
    rosbag::Bag bag(tmp.string(), rosbag::bagmode::Write);
    for (const auto& [t, k, i] : order) {
      const ros::Time stamp = RosTime(t);
      bag.write(tracks[k].topic, stamp, ToMessage(tracks[k], tracks[k].poses[i], stamp));
    }
    bag.close();
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error(fmt::format("{}: cannot write the bag: {}", path.string(), e.what()));
  }
  fs::rename(tmp, path);
}

}  // namespace swarmfuse::rosbag_io
