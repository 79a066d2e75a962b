// A jump in one drone's VIO stream: where it is, and the 4-DoF transform it
// applied to the VIO frame.
//
// A VIO that jumps or resets keeps running in a new frame: after the jump at
// t, its poses are J·V with V those it would have given. Once the innovation
// test (HealthMonitor::TestInnovation) says a drone's new measurements
// disagree with its VIO motion, the jump is located in the stream: the step
// between consecutive samples farthest from what the earlier sample's
// velocity predicts. Applying J⁻¹ to the samples from t on stitches the
// stream back into one frame, and the window is repaired around it
// (SwarmEstimator::RepairJump): the drone's chain is cut at the jump and
// re-aligned with J instead of kept across it.
#ifndef SWARMFUSE_ESTIMATOR_VIO_JUMP_H_
#define SWARMFUSE_ESTIMATOR_VIO_JUMP_H_

#include <deque>
#include <optional>

#include "core/measurements.h"
#include "core/pose4.h"

namespace swarmfuse {

struct VioJump {
  Time t = 0.0;  // the first sample after the jump
  Pose4 J;       // new VIO frame ← old
  double step_m = 0.0;
  double step_yaw_rad = 0.0;
};

// The largest step of `samples` (time-ordered) after `after` whose position
// is at least min_step_m from the velocity's prediction or whose yaw turns
// at least min_step_yaw_rad, over gaps of at most max_gap_s; nullopt if none.
std::optional<VioJump> LocateVioJump(const std::deque<VioSample>& samples, Time after,
                                     double min_step_m, double min_step_yaw_rad, double max_gap_s);

// C·s: the sample in the frame C maps its VIO frame to.
VioSample TransformedVio(const VioSample& s, const Pose4& C);

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_VIO_JUMP_H_
