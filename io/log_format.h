// Names and version of the on-disk log format (docs/log-format.md).
#ifndef SWARMFUSE_IO_LOG_FORMAT_H_
#define SWARMFUSE_IO_LOG_FORMAT_H_

#include <string_view>

#include "core/swarm_log.h"

namespace swarmfuse::io {

// Bumped on any change a reader of the previous version would misread.
inline constexpr int kFormatVersion = 1;

inline constexpr const char* kMetaFile = "meta.yaml";
inline constexpr const char* kGroundTruthFile = "groundtruth.csv";
inline constexpr const char* kDetectionTruthFile = "detection_truth.csv";
inline constexpr const char* kVioFile = "vio.csv";
inline constexpr const char* kUwbFile = "uwb.csv";
inline constexpr const char* kDetectionsFile = "detections.csv";
inline constexpr const char* kHeightFile = "height.csv";  // optional

// Plausibility limits (docs/log-format.md, "Limits"). A value beyond them is
// a corrupt file, not a flight, and would overflow the estimators'
// arithmetic (a VIO coordinate of 1e300 squared is inf) or make the replay
// step at 100 Hz across centuries. The reader refuses it with file and line.
inline constexpr double kMaxAbsTimeS = 1e10;     // |t|: Unix time up to the year 2286
inline constexpr double kMaxLogSpanS = 86400.0;  // every stamp within a day of the median VIO stamp
inline constexpr double kMaxAbsPositionM = 1e5;  // positions, detections, ranges, biases: 100 km
inline constexpr double kMaxLeverArmM = 100.0;   // antenna and camera offsets in the body frame
inline constexpr double kMaxSpeedMps = 1e4;      // VIO velocities
inline constexpr double kMinSigmaM = 1e-6;       // a standard deviation of a length, and of
inline constexpr double kMaxSigmaM = 1e5;        //   each axis of a detection covariance
inline constexpr double kMaxSigmaBearingRad = 10.0;
inline constexpr double kMaxPixels = 1e6;  // focal lengths, principal point, boxes
inline constexpr double kMaxAbsPowerDbm = 1e3;
inline constexpr double kMinRangeScale = 0.1, kMaxRangeScale = 10.0;  // range_calibration scale

// "yaw_aligned_body" / "camera", as written in meta.yaml.
std::string_view DetectionFrameName(DetectionFrame frame);

}  // namespace swarmfuse::io

#endif  // SWARMFUSE_IO_LOG_FORMAT_H_
