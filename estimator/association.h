// Association: gives anonymous detections the id of the drone they see.
//
// All drones look alike, so a detector cannot tell which drone it saw
// (target kAnonymousDrone). Each anonymous detection of an initialized
// observer is matched to the drone whose predicted position (current
// alignment × VIO) it is closest to, one-to-one per observer and frame, by
// least disparity under a gate (the paper's ID matching). Unmatched
// detections are outliers (refused), and before its observer is
// initialized a detection cannot be placed at all.
//
// A detection from a frontend track (track_id >= 0) keeps its track's
// earlier label while that drone stays within the gate and within
// relabel_margin_m of the best other drone; otherwise the track is matched
// again, which is how a label swapped where two drones cross is corrected.
#ifndef SWARMFUSE_ESTIMATOR_ASSOCIATION_H_
#define SWARMFUSE_ESTIMATOR_ASSOCIATION_H_

#include <map>
#include <utility>
#include <vector>

#include "core/measurements.h"
#include "core/relative_estimator.h"
#include "estimator/drone_states.h"

namespace swarmfuse {

struct AssociationOptions {
  double match_gate_m = 0.6;  // largest disparity of a matched detection
  // A track's label is kept unless another drone is closer by more than this.
  double relabel_margin_m = 0.25;
  double forget_track_after_s = 5.0;  // a track unseen this long loses its label
  // The observer broadcasts its own anonymous detections with the label its
  // matching gave (SwarmEstimator::TakeOutgoingDetections); the others take
  // that label as given and label only what it could not (issue #13).
  bool broadcast_labels = true;
};

struct AssociationCounters {
  size_t matched = 0;     // labelled by least disparity
  size_t kept = 0;        // labelled by their track's earlier label
  size_t relabelled = 0;  // a track whose label changed
  size_t refused = 0;     // no drone within the gate
  size_t unplaced = 0;    // observer not initialized yet
};

class Association {
 public:
  explicit Association(AssociationOptions options) : options_(options) {}

  // Identified detections pass through; anonymous ones come out with the
  // matched target, or not at all: then in `unresolved` (when given), as
  // candidate sightings of drones not yet initialized.
  std::vector<Detection> Resolve(const std::vector<Detection>& detections,
                                 const std::map<DroneId, VioSample>& vio, const DroneStates& drones,
                                 std::vector<Detection>* unresolved = nullptr);

  const AssociationOptions& options() const { return options_; }
  const AssociationCounters& counters() const { return counters_; }
  // The labels given (and refusals) since the last call.
  std::vector<DetectionLabel> TakeLabels() { return std::exchange(labels_, {}); }

 private:
  struct TrackLabel {
    DroneId drone = kAnonymousDrone;
    Time last_seen = 0.0;
  };
  // One observer's anonymous detections against `predicted` (candidate →
  // position in the observer's yaw-aligned frame).
  void ResolveObserver(DroneId observer, const std::vector<Detection>& list,
                       const std::map<DroneId, Eigen::Vector3d>& predicted,
                       std::vector<Detection>* out, std::vector<Detection>* unresolved);
  void Record(const Detection& d, DroneId label, bool kept);

  AssociationOptions options_;
  AssociationCounters counters_;
  std::map<std::pair<DroneId, int>, TrackLabel> tracks_;  // (observer, track id)
  std::vector<DetectionLabel> labels_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_ASSOCIATION_H_
