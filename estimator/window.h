// The sliding window of keyframes, as the estimator's components share it.
//
// A keyframe maps every drone with VIO at its time to a pose variable: a new
// one (key {drone, keyframe id}), or, for a hovering drone under pruning, the
// drone's variable of an earlier keyframe (a merged variable). Each variable
// keeps the VIO it was created at (its anchor): measurements are moved onto
// the variable through the drone's VIO motion since then.
#ifndef SWARMFUSE_ESTIMATOR_WINDOW_H_
#define SWARMFUSE_ESTIMATOR_WINDOW_H_

#include <deque>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "core/keys.h"
#include "core/measurements.h"
#include "core/observations.h"
#include "core/pose4.h"

namespace swarmfuse {

// What a keyframe would add to the window without hover pruning: the
// experiment's "before pruning" counts.
struct UnprunedCounts {
  int residuals = 0;
  int variables = 0;
};

struct Keyframe {
  KeyframeId id = 0;
  Time t = 0.0;
  std::map<DroneId, VioSample> vio;
  std::map<DroneId, VariableKey> var;
  std::map<DroneId, bool> hover;
  // Moved onto this keyframe's variables. Whether one is in the graph is the
  // graph's to say (SlidingWindowGraph::FactorOf(id)).
  std::vector<RangeObservation> ranges;
  std::vector<DetectionObservation> detections;
  // Height samples of the drones whose variable this keyframe made (their
  // floor_m is set when the factor goes in).
  std::vector<HeightObservation> heights;
  std::set<MeasurementId> refused;  // ranges the gate refused: outliers for good
  UnprunedCounts unpruned;
};

// A pose variable's anchor: the drone's VIO at the variable's own keyframe
// and drone k's VIO position there. It outlives that keyframe while a later
// one still uses the variable (merged).
struct VariableAnchor {
  VioSample vio;
  std::optional<Eigen::Vector3d> self_p;
};

class Window {
 public:
  bool empty() const { return keyframes_.empty(); }
  size_t size() const { return keyframes_.size(); }
  const Keyframe& front() const { return keyframes_.front(); }
  const Keyframe& back() const { return keyframes_.back(); }
  Keyframe& back() { return keyframes_.back(); }
  std::deque<Keyframe>::const_iterator begin() const { return keyframes_.begin(); }
  std::deque<Keyframe>::const_iterator end() const { return keyframes_.end(); }
  std::deque<Keyframe>& keyframes() { return keyframes_; }
  const std::deque<Keyframe>& keyframes() const { return keyframes_; }

  // Drone d's variable in the newest keyframe that has one.
  std::optional<VariableKey> NewestVariable(DroneId d) const;
  // Whether any keyframe has a variable of drone d.
  bool Contains(DroneId d) const;
  // The keyframe before `kf` (by id) that has a variable of drone d.
  const Keyframe* PreviousWith(const Keyframe& kf, DroneId d) const;
  // How many keyframes use the variable (more than one when merged).
  int References(const VariableKey& key) const;

  // Anchors of every variable of the window, whether or not its drone is
  // initialized (in the graph).
  std::map<VariableKey, VariableAnchor>& anchors() { return anchors_; }
  const std::map<VariableKey, VariableAnchor>& anchors() const { return anchors_; }
  const VariableAnchor& anchor(const VariableKey& key) const { return anchors_.at(key); }

 private:
  std::deque<Keyframe> keyframes_;
  std::map<VariableKey, VariableAnchor> anchors_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_WINDOW_H_
