// In-memory form of a swarm log (see docs/log-format.md). The simulator
// produces it, io/ reads and writes it, importers build it.
#ifndef SWARMFUSE_CORE_SWARM_LOG_H_
#define SWARMFUSE_CORE_SWARM_LOG_H_

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/measurements.h"

namespace swarmfuse {

// Per-pair UWB calibration: corrected = scale * measured - bias.
struct RangeCalibration {
  double bias_m = 0.0;
  double scale = 1.0;
};

// Pinhole camera, forward looking, with its pose in the body frame.
struct CameraModel {
  double fx = 430.0, fy = 430.0, cx = 320.0, cy = 240.0;
  int width = 640, height = 480;
  Eigen::Vector3d p_body_camera = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_body_camera = Eigen::Quaterniond::Identity();
};

// Sensor noise figures, where the source knows them. NaN = unknown.
struct NoiseFigures {
  double uwb_std_m = kUnknown;
  double uwb_outlier_rate = kUnknown;
  // Random walks: σ per axis after d metres is vio_pos_drift_per_m·√d, yaw σ
  // after t seconds is vio_yaw_drift_rad_per_s·√t (variance ∝ distance, time).
  double vio_pos_drift_per_m = kUnknown;
  double vio_yaw_drift_rad_per_s = kUnknown;
  double det_bearing_px = kUnknown;
  double det_depth_coeff = kUnknown;  // σ_z = coeff·z²
};

struct Provenance {
  std::string kind;              // "simulated" or "imported"
  std::string scenario;          // simulated
  uint64_t seed = 0;             // simulated
  std::string software_version;  // simulated
  std::string dataset;           // imported
  std::string sequence;          // imported
  std::string notes;
};

enum class DetectionFrame { kYawAlignedBody, kCamera };

struct LogMeta {
  std::vector<DroneId> drones;
  // Fixed UWB anchors: one node per constellation whose antennas are the
  // anchors, in a frame of its own. Its VIO is a constant pose, so an
  // estimator treats it as a drone that never moves; it runs no estimator and
  // is not scored. Disjoint from `drones`.
  std::vector<DroneId> anchors;
  // UWB antenna lever arms in each drone's body frame. A drone without an
  // entry has one antenna at its origin.
  std::map<DroneId, std::vector<Eigen::Vector3d>> antennas;
  std::map<std::pair<DroneId, DroneId>, RangeCalibration> range_calibration;
  std::optional<CameraModel> camera;
  // Frame of detections.csv. In memory, detections are always yaw-aligned.
  DetectionFrame detection_frame = DetectionFrame::kYawAlignedBody;
  NoiseFigures noise;
  Provenance provenance;
};

// Every id a stream row may carry: the drones and the anchors.
inline std::set<DroneId> NodeIds(const LogMeta& meta) {
  std::set<DroneId> ids(meta.drones.begin(), meta.drones.end());
  ids.insert(meta.anchors.begin(), meta.anchors.end());
  return ids;
}

struct SwarmLog {
  LogMeta meta;
  std::vector<GroundTruthSample> groundtruth;  // may be empty
  std::vector<VioSample> vio;
  std::vector<UwbRange> uwb;
  std::vector<Detection> detections;
  std::vector<HeightSample> heights;  // optional: a downward range sensor
  // Frontend detections' true drones (ground truth like `groundtruth`).
  std::vector<DetectionTruth> detection_truth;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_CORE_SWARM_LOG_H_
