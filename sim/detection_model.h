// Visual detections of drones by a forward stereo depth camera running a CNN
// detector: bearing from the box centre, depth from stereo.
#ifndef SWARMFUSE_SIM_DETECTION_MODEL_H_
#define SWARMFUSE_SIM_DETECTION_MODEL_H_

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <vector>

#include "core/measurements.h"
#include "core/swarm_log.h"
#include "sim/flight.h"
#include "sim/random.h"

namespace swarmfuse::sim {

enum class DetectionSource { kModel, kFrontend };

struct DetectionOptions {
  bool enabled = true;
  double rate_hz = 20.0;  // images per drone per second
  // Field of view and focal length define the pinhole camera: the image is
  // 2·f·tan(fov/2) pixels wide/high, so "inside the FOV" = "inside the image".
  double fov_horizontal_deg = 87.0;
  double fov_vertical_deg = 58.0;
  double focal_px = 430.0;
  double min_range_m = 0.3;
  double max_range_m = 6.0;
  // Stereo depth: σ_z = z²·disparity_std_px / (focal_px·baseline_m).
  double baseline_m = 0.05;
  double disparity_std_px = 0.08;
  double bearing_std_px = 2.0;        // σ of the box centre, per pixel axis
  double miss_rate = 0.1;             // a visible drone goes undetected
  double false_positive_rate = 0.01;  // spurious detections per image
  // Targets are reported with id -1 (the detector cannot tell drones apart).
  bool anonymous = false;
  // Where detections come from: this geometric model, or the visual
  // frontend on rendered images (apps/frontend_detections.h; always
  // anonymous, with track ids). The simulator itself runs the model only.
  DetectionSource source = DetectionSource::kModel;
  // Occlusion: a nearer drone hides a farther one within its angular radius.
  double drone_radius_m = 0.2;
  // Physical size that sets the bounding box.
  double drone_width_m = 0.35;
  double drone_height_m = 0.15;
  // Camera extrinsics: at this body-frame position, looking along body x,
  // pitched up by camera_pitch_deg.
  Eigen::Vector3d camera_position_body = Eigen::Vector3d(0.1, 0.0, 0.0);
  double camera_pitch_deg = 0.0;
  // Frame detections.csv is written in (meta.detection_frame); in memory they
  // are always in the observer's yaw-aligned body frame.
  DetectionFrame output_frame = DetectionFrame::kCamera;
};

// The camera the options describe (optical frame: z forward, x right, y down).
CameraModel MakeCamera(const DetectionOptions& opts);

enum class Visibility { kVisible, kBehind, kOutOfRange, kOutOfFov, kOccluded };

class DetectionModel {
 public:
  // Throws std::invalid_argument on inconsistent options.
  DetectionModel(const DetectionOptions& opts, uint64_t seed);

  const CameraModel& camera() const { return camera_; }
  const DetectionOptions& options() const { return opts_; }

  // A world point in the observer's camera frame.
  Eigen::Vector3d ToCamera(const DroneState& observer, const Eigen::Vector3d& p_world) const;
  // Geometric visibility of states[target] from states[observer], before
  // misses; the other entries are potential occluders.
  Visibility Check(size_t observer, size_t target, const std::vector<DroneState>& states) const;

  // One image of drone ids[observer] at time t: visible drones minus misses,
  // plus false positives, in the yaw-aligned body frame with covariance.
  // Each observer draws from its own stream.
  std::vector<Detection> Observe(Time t, size_t observer, const std::vector<DroneId>& ids,
                                 const std::vector<DroneState>& states);

  // A camera-frame measurement to a Detection: covariance from the pixel and
  // depth sigmas, box from the drone size, then rotated into the yaw-aligned
  // body frame with the observer's true attitude.
  Detection MakeDetection(Time t, DroneId observer, DroneId target, const DroneState& obs, double u,
                          double v, double z) const;
  double DepthStd(double z) const;

 private:
  Rng& ObserverRng(DroneId id);

  DetectionOptions opts_;
  CameraModel camera_;
  uint64_t seed_;
  Eigen::Matrix3d R_body_camera_;
  std::map<DroneId, Rng> rngs_;
};

}  // namespace swarmfuse::sim

#endif  // SWARMFUSE_SIM_DETECTION_MODEL_H_
