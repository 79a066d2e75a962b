// Plain measurement structs shared by the simulator, the log format, the
// estimators and the transports.
#ifndef SWARMFUSE_CORE_MEASUREMENTS_H_
#define SWARMFUSE_CORE_MEASUREMENTS_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <optional>

#include "core/pose4.h"
#include "core/types.h"

namespace swarmfuse {

inline constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

// One VIO output of a drone, in that drone's own (gravity-aligned) VIO frame.
struct VioSample {
  Time t = 0.0;
  DroneId drone = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();            // m
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // world_vio ← body
  Eigen::Vector3d v = Eigen::Vector3d::Zero();            // m/s, VIO frame
};

// The 4-DoF pose of a VIO sample (roll and pitch dropped).
inline Pose4 ToPose4(const VioSample& s) { return Pose4FromPose6(s.p, s.q); }

// A two-way UWB range between an antenna of `from` and an antenna of `to`.
struct UwbRange {
  Time t = 0.0;
  DroneId from = 0;
  DroneId to = 0;
  double range_m = 0.0;
  double std_m = kUnknown;  // NaN: use the configured default
  double power_dbm = kUnknown;
  int from_antenna = 0;  // index into LogMeta::antennas of `from`
  int to_antenna = 0;
};

// A downward range sensor's reading: drone's height above whatever is below
// it (the floor, or an obstacle's top).
struct HeightSample {
  Time t = 0.0;
  DroneId drone = 0;
  double range_m = 0.0;     // m
  double std_m = kUnknown;  // NaN: use the configured default
};

// Pixel bounding box of a detection: top-left corner, width and height.
struct BoundingBox {
  double u = 0, v = 0, w = 0, h = 0;
};

// The position of drone `target` measured by drone `observer`, expressed in
// the observer's yaw-aligned body frame (z up, x along the heading).
inline constexpr int kNoTrack = -1;

struct Detection {
  Time t = 0.0;
  DroneId observer = 0;
  DroneId target = kAnonymousDrone;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();               // m
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e-2;  // m²
  std::optional<BoundingBox> bbox;
  // The frontend's track the detection came from (kNoTrack: none, e.g. the
  // geometric model). An observer keeps a track's label while it lasts.
  int track_id = kNoTrack;
};

// Which drone the renderer drew in a frontend detection's box: ground truth,
// kept apart from the detections (an estimator sees it only as an oracle).
// drone = kAnonymousDrone: the box holds no drone (clutter).
struct DetectionTruth {
  Time t = 0.0;
  DroneId observer = 0;
  int track_id = 0;
  DroneId drone = kAnonymousDrone;
};

// Ground-truth pose of a drone in the shared world frame.
struct GroundTruthSample {
  Time t = 0.0;
  DroneId drone = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // world ← body
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_CORE_MEASUREMENTS_H_
