// KeyframePolicy: which frames become keyframes, and which drones hover.
//
// The paper's rules (Xu et al. 2020, §IV-B): a frame is a keyframe when a
// drone appears that the window has no variable of, when drone k moved more
// than td0 since the last keyframe, or more than td1 with a detection by or
// of k. Ours: the motion rules may apply to every drone (any_drone_motion),
// and a keyframe also comes after max_interval_s without one.
//
// Hover pruning (paper §IV-C): a drone that has not moved since its previous
// variable's keyframe keeps that variable instead of getting a new one.
#ifndef SWARMFUSE_ESTIMATOR_KEYFRAME_POLICY_H_
#define SWARMFUSE_ESTIMATOR_KEYFRAME_POLICY_H_

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/measurements.h"
#include "estimator/window.h"

namespace swarmfuse {

struct KeyframeOptions {
  double td0_m = 0.4;  // keyframe when drone k moved this far
  double td1_m = 0.2;  // ... or this far with a detection by or of k
  // Also a keyframe after this long without one (0 = never). Lets a window
  // advance while drone k hovers and others move; not in the paper.
  double max_interval_s = 1.0;
  int window_size = 50;
  // Apply the motion rules to every drone, not only k (not in the paper).
  bool any_drone_motion = true;
};

struct HoverPruningOptions {
  bool enabled = false;
  double max_displacement_m = 0.02;  // VIO displacement since the variable's keyframe
  double max_yaw_change_rad = 0.05;
  // A merged variable spans at most this long (≤ 0: no limit). Measurements
  // are moved onto it through the drone's VIO motion since its keyframe, VIO
  // yaw drift included: over a long hover that drift, treated as motion,
  // turns into metres × radians of error. Not in the paper.
  double max_span_s = 3.0;
  // A merged variable of another drone also ends once drone k has moved this
  // far (VIO displacement, ≤ 0: no limit). The window lives in k's VIO frame,
  // whose drift grows with k's motion: a drone that hovers in the world then
  // moves in that frame, by ≈ 1 cm per 0.1 m that k flies. Not in the paper.
  double max_self_motion_m = 0.1;
  // A range between two hovering drones: kDrop discards it (default, the
  // paper's behaviour); kMerge adds its information to the existing factor
  // between the same two variables (a row of its measurement stack, or with
  // stack_measurements off, a weighted mean into the newest such range).
  enum class RangePolicy { kDrop, kMerge };
  RangePolicy range_policy = RangePolicy::kDrop;
};

// "drop" or "merge", case-insensitive; throws std::invalid_argument naming
// the valid ones.
HoverPruningOptions::RangePolicy ParseRangePolicy(std::string_view name);
std::string RangePolicyName(HoverPruningOptions::RangePolicy policy);

// Throws std::invalid_argument naming the field on inconsistent options.
void ValidateKeyframeOptions(const KeyframeOptions& options);

class KeyframePolicy {
 public:
  KeyframePolicy(DroneId self, KeyframeOptions keyframes, HoverPruningOptions pruning);

  // Whether the frame at tf, with these VIO samples and (identified)
  // detections, becomes a keyframe of `window`.
  bool IsKeyframe(const Window& window, Time tf, const std::map<DroneId, VioSample>& vio,
                  const std::vector<Detection>& detections) const;

  // Whether drone d, at VIO sample s, still is its variable v: pruning is on,
  // it hovers (VIO motion since v's keyframe below the thresholds), v spans
  // at most max_span_s, and k itself (at self_p) has moved at most
  // max_self_motion_m since.
  bool Hovers(DroneId d, const VariableAnchor& v, const VioSample& s,
              const std::optional<Eigen::Vector3d>& self_p) const;

  const KeyframeOptions& options() const { return keyframes_; }
  const HoverPruningOptions& pruning() const { return pruning_; }

 private:
  DroneId self_;
  KeyframeOptions keyframes_;
  HoverPruningOptions pruning_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_KEYFRAME_POLICY_H_
