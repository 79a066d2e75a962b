// HeightTracker: the downward range sensors' samples that reach drone k, and
// each drone's floor height in its own VIO frame.
//
// A drone's floor f_d is the median of z_d^vio(t) − h_d(t) over its samples
// of the last floor_window_s: robust to obstacle tops (they read short, so
// they raise z − h) as long as the drone is over the floor most of the time,
// and it follows a slow VIO z drift. Drone k's height factors put drone d's
// pose at z = f_k + h_d in k's frame; until k has min_floor_samples of its
// own, there are none.
#ifndef SWARMFUSE_ESTIMATOR_HEIGHT_TRACKER_H_
#define SWARMFUSE_ESTIMATOR_HEIGHT_TRACKER_H_

#include <deque>
#include <map>
#include <optional>
#include <vector>

#include "core/measurements.h"
#include "estimator/frame_builder.h"
#include "factors/loss.h"

namespace swarmfuse {

struct HeightOptions {
  // Height factors from the logs' height.csv (when a log has one), and the
  // z mirror of the initialization resolved by them.
  bool use = true;
  double sigma_m = 0.05;  // when a sample carries no std
  // Obstacle tops and clutter read short: robust by default.
  LossOptions loss{LossKind::kCauchy, 2.0};
  // A keyframe takes the sample nearest its time, at most this far from it,
  // moved to the keyframe by the drone's VIO z motion.
  double max_gap_s = 0.1;
  int min_floor_samples = 30;
  double floor_window_s = 30.0;
};

// Throws std::invalid_argument naming the field on inconsistent options.
void ValidateHeightOptions(const HeightOptions& options);

class HeightTracker {
 public:
  explicit HeightTracker(HeightOptions options);

  // Keeps a frame's samples, each with its drone's VIO z at its stamp (a
  // sample without VIO there is dropped), and forgets those older than
  // floor_window_s.
  void Add(const std::vector<HeightSample>& samples, const FrameBuilder& frames);

  // Drone d's floor height in its own VIO frame; nullopt with fewer than
  // min_floor_samples samples in the window.
  std::optional<double> Floor(DroneId d) const;
  // Every drone's floor that is known.
  std::map<DroneId, double> Floors() const;

  // Drone d's height above what is below it at t, whose VIO z is z_vio_t:
  // the sample nearest t within max_gap_s, moved by the VIO z motion
  // between them. (height, σ); nullopt without a sample near t.
  std::optional<std::pair<double, double>> HeightAt(DroneId d, Time t, double z_vio_t) const;

  const HeightOptions& options() const { return options_; }

 private:
  struct Entry {
    Time t;
    double range_m, sigma_m, z_vio;
  };
  HeightOptions options_;
  std::map<DroneId, std::deque<Entry>> samples_;  // per drone, by stamp
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_HEIGHT_TRACKER_H_
