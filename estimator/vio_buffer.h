// A time-ordered buffer of one drone's VIO samples with interpolation.
#ifndef SWARMFUSE_ESTIMATOR_VIO_BUFFER_H_
#define SWARMFUSE_ESTIMATOR_VIO_BUFFER_H_

#include <deque>
#include <optional>

#include "core/measurements.h"
#include "core/pose4.h"

namespace swarmfuse {

class VioBuffer {
 public:
  // Keeps time order whatever the arrival order; an exact duplicate stamp
  // replaces the stored sample.
  void Insert(const VioSample& s);

  // The sample at t: interpolated (lerp position and velocity, slerp
  // attitude) between neighbours at most `max_gap` apart, or extrapolated
  // with the last velocity for at most `max_extrapolation` past the newest.
  std::optional<VioSample> At(Time t, double max_gap, double max_extrapolation) const;

  const VioSample* Latest() const { return samples_.empty() ? nullptr : &samples_.back(); }
  bool empty() const { return samples_.empty(); }
  size_t size() const { return samples_.size(); }
  const std::deque<VioSample>& samples() const { return samples_; }
  // Replaces every sample at or after t by C·sample (a repaired VIO jump).
  void TransformFrom(Time t, const Pose4& C);
  // Drops samples older than t, keeping one at or before t for interpolation.
  void PruneBefore(Time t);

 private:
  std::deque<VioSample> samples_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_VIO_BUFFER_H_
