// Measurements against motion-capture truth: how far each imported range or
// detection is from what the ground truth says. Importers report these
// figures; tests check them.
#ifndef SWARMFUSE_IO_IMPORTERS_TRUTH_CHECK_H_
#define SWARMFUSE_IO_IMPORTERS_TRUTH_CHECK_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/swarm_log.h"

namespace swarmfuse::importers {

// Ground-truth poses of all drones, interpolated at arbitrary times.
class TruthTrack {
 public:
  // `max_gap_s`: no interpolation across gaps longer than this.
  TruthTrack(const std::vector<GroundTruthSample>& gt, double max_gap_s);

  struct Pose {
    Eigen::Vector3d p;
    Eigen::Quaterniond q;  // world ← body
  };
  // Linear in position, slerp in attitude; nullopt outside the drone's span
  // or across a gap.
  std::optional<Pose> At(DroneId drone, Time t) const;

 private:
  double max_gap_s_;
  std::map<DroneId, std::vector<GroundTruthSample>> tracks_;
};

struct ErrorStats {
  size_t count = 0;
  double mean = 0, stddev = 0, median = 0;
  double robust_sigma = 0;  // 1.4826 · median absolute deviation
  double p95_abs = 0, max_abs = 0;
};
ErrorStats ComputeErrorStats(std::vector<double> errors);
// "median +0.012, robust σ 0.090, mean +0.030, σ 0.182, |.|95% 0.437, max 0.820 (n 123)".
std::string FormatErrorStats(const ErrorStats& s, int decimals = 3);

// range − true distance between the two antennas (lever arms from
// meta.antennas, the drone origin without them); nullopt unless both drones
// have truth at its time.
std::optional<double> UwbRangeError(const SwarmLog& log, const TruthTrack& truth,
                                    const UwbRange& u);
// UwbRangeError of each range that has one.
std::vector<double> UwbRangeErrors(const SwarmLog& log, const TruthTrack& truth);

// Errors of detections against the truth relative position in the
// observer's yaw-aligned body frame, for identified targets with truth.
struct DetectionErrors {
  std::vector<double> position_m;   // |p − p_true|
  std::vector<double> range_m;      // |p| − |p_true|
  std::vector<double> bearing_rad;  // azimuth difference, wrapped
  std::vector<double> true_range_m;
};
DetectionErrors ComputeDetectionErrors(const SwarmLog& log, const TruthTrack& truth);

// Path length of each drone's ground truth.
std::map<DroneId, double> PathLengths(const std::vector<GroundTruthSample>& gt);

}  // namespace swarmfuse::importers

#endif  // SWARMFUSE_IO_IMPORTERS_TRUTH_CHECK_H_
