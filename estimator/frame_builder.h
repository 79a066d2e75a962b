// FrameBuilder: buffers what reaches drone k and cuts it into frames.
//
// Frames tick at rate_hz on a fixed grid and are built delay_s after their
// time, so that broadcasts with latency have arrived. A frame holds every
// drone's VIO interpolated to its time and the ranges and detections stamped
// shortly before it. The frame clock starts at drone k's first VIO sample.
#ifndef SWARMFUSE_ESTIMATOR_FRAME_BUILDER_H_
#define SWARMFUSE_ESTIMATOR_FRAME_BUILDER_H_

#include <map>
#include <optional>
#include <vector>

#include "core/messages.h"
#include "estimator/vio_buffer.h"
#include "estimator/vio_jump.h"

namespace swarmfuse {

struct FrameOptions {
  double rate_hz = 100.0;
  // Frames are built this long after their time so that broadcasts with
  // latency have arrived. Outputs stay real-time through the prediction.
  double delay_s = 0.05;
  double max_vio_gap_s = 0.2;            // longest VIO gap interpolated over
  double max_vio_extrapolation_s = 0.1;  // for frames
  double max_prediction_extrapolation_s = 0.3;
  // A measurement joins a frame when it is stamped at most
  // kJoinPeriods / rate_hz + join_margin_s before it; older ones are dropped.
  double join_margin_s = 0.05;
  // VIO kept per drone behind the newest frame: measurements of the last
  // keyframe interval are moved onto the keyframe through it.
  double vio_history_s = 2.0;
};

// A measurement may be stamped up to one and a half frame periods before its
// frame: with jitter, a 100 Hz stream lands in every frame.
inline constexpr double kJoinPeriods = 1.5;

// Throws std::invalid_argument naming the field on inconsistent options.
void ValidateFrameOptions(const FrameOptions& options);

// One frame: every drone's VIO at t (drones without VIO there are absent)
// and the measurements that joined it.
struct Frame {
  Time t = 0.0;
  std::map<DroneId, VioSample> vio;
  std::vector<UwbRange> ranges;
  std::vector<Detection> detections;
  std::vector<HeightSample> heights;
};

class FrameBuilder {
 public:
  FrameBuilder(DroneId self, FrameOptions options);

  // Buffers a message. Self-ranges, non-finite ranges and self-detections
  // are dropped here.
  void OnMessage(const BroadcastMessage& msg);

  // The time of the next frame due at `now`, advancing the clock past it;
  // nullopt when none is due (or drone k has no VIO yet).
  std::optional<Time> NextDue(Time now);

  // Builds the frame at tf: takes its due measurements out of the buffers
  // (even when no frame results) and trims VIO history. nullopt when drone
  // k has no VIO yet, or none at tf.
  std::optional<Frame> Build(Time tf);

  // Drone d's VIO at t (interpolated, or extrapolated for at most
  // `max_extrapolation`), nullopt without one.
  std::optional<VioSample> VioAt(DroneId d, Time t, double max_extrapolation) const;
  // The same with max_vio_extrapolation_s (frames and their measurements).
  std::optional<VioSample> VioAt(DroneId d, Time t) const;

  // The newest VIO stamp of drone d, if it ever sent one.
  std::optional<Time> LatestVio(DroneId d) const {
    auto it = vio_.find(d);
    if (it == vio_.end() || it->second.empty()) return std::nullopt;
    return it->second.Latest()->t;
  }
  // The largest jump of drone d's buffered VIO after `after` (vio_jump.h).
  std::optional<VioJump> LocateJump(DroneId d, Time after, double min_step_m,
                                    double min_step_yaw_rad) const;
  // From `from` on, drone d's VIO (buffered and still to come) is C·VIO:
  // a repaired jump.
  void CorrectVio(DroneId d, Time from, const Pose4& C);

  const FrameOptions& options() const { return options_; }

 private:
  VioSample Corrected(const VioSample& s) const;

  DroneId self_;
  FrameOptions options_;
  std::map<DroneId, VioBuffer> vio_;
  std::vector<UwbRange> pending_ranges_;
  std::vector<Detection> pending_detections_;
  std::vector<HeightSample> pending_heights_;
  Time next_t_ = -1.0;
  // Per drone, from each stamp on, the correction of its VIO (cumulative).
  std::map<DroneId, std::map<Time, Pose4>> corrections_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_FRAME_BUILDER_H_
