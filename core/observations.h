// One observation type per sensor: a measurement as the estimator keeps it
// and the factors take it, moved onto pose variables and calibrated.
//
// The wire forms in core/measurements.h (UwbRange, Detection, VioSample) are
// what sensors, logs and broadcasts carry; each becomes one of these when the
// estimator puts it on a keyframe, and the factor constructors take these
// directly (factors/). Validation is the factors' (e.g. a σ must be > 0).
#ifndef SWARMFUSE_CORE_OBSERVATIONS_H_
#define SWARMFUSE_CORE_OBSERVATIONS_H_

#include <Eigen/Core>

#include "core/keys.h"
#include "core/pose4.h"
#include "core/types.h"

namespace swarmfuse {

// A UWB range between antenna arm_i of drone i's pose and arm_j of drone j's,
// each arm in its pose's yaw-aligned body frame.
struct RangeObservation {
  MeasurementId id = 0;  // the estimator's handle (0 outside an estimator)
  DroneId i = 0, j = 0;
  double range_m = 0.0;  // d_meas, m (scaled by the pair's range calibration)
  double sigma_m = 0.1;  // σ of d_meas, m
  double bias_m = 0.0;   // b_ij, m, subtracted from d_meas
  Eigen::Vector3d arm_i = Eigen::Vector3d::Zero();
  Eigen::Vector3d arm_j = Eigen::Vector3d::Zero();

  double corrected_range() const { return range_m - bias_m; }
};

// Drone `target`'s position z in the yaw-aligned frame of drone `observer`'s
// pose (minus the sensor offset o of the observer).
struct DetectionObservation {
  MeasurementId id = 0;
  DroneId observer = 0, target = 0;
  Eigen::Vector3d z = Eigen::Vector3d::Zero();                      // m
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity() * 1e-2;  // of z, m²
  Eigen::Vector3d sensor_offset = Eigen::Vector3d::Zero();          // o, m
  // The target's VIO motion from its own pose's keyframe to the detection,
  // in its yaw frame: z sees the target that much later than its pose. Zero
  // for a factor, which takes z at the target pose's time.
  Eigen::Vector3d target_delta = Eigen::Vector3d::Zero();
};

// Drone `drone`'s height above the floor at its pose, with the floor's
// height in the estimating drone's VIO frame (factors/height_factor.h).
struct HeightObservation {
  MeasurementId id = 0;
  DroneId drone = 0;
  double height_m = 0.0;  // h_meas, m
  double floor_m = 0.0;   // f, m
  double sigma_m = 0.05;  // σ of h_meas, m
};

// A drone's own VIO motion between two of its poses a → b, in a's frame.
struct VioMotionObservation {
  Pose4 delta;                                     // z_δ
  Matrix4 sqrt_information = Matrix4::Identity();  // L, LᵀL = Σ⁻¹
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_CORE_OBSERVATIONS_H_
