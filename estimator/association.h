// Association: gives anonymous detections the id of the drone they see.
//
// All drones look alike, so a detector may not tell which drone it saw
// (target kAnonymousDrone). Each anonymous detection of an initialized
// observer is matched to the drone whose predicted position (current
// alignment × VIO) it is closest to, one-to-one per observer and frame, by
// least disparity under a gate. Unmatched detections are outliers, and
// before its observer is initialized a detection cannot be placed at all.
// The frontend's ID matching (images → tracks) plugs in here.
#ifndef SWARMFUSE_ESTIMATOR_ASSOCIATION_H_
#define SWARMFUSE_ESTIMATOR_ASSOCIATION_H_

#include <map>
#include <vector>

#include "core/measurements.h"
#include "estimator/drone_states.h"

namespace swarmfuse {

struct AssociationOptions {
  double match_gate_m = 0.6;  // largest disparity of a matched detection
};

class Association {
 public:
  explicit Association(AssociationOptions options) : options_(options) {}

  // Identified detections pass through; anonymous ones come out with the
  // matched target, or not at all.
  std::vector<Detection> Resolve(const std::vector<Detection>& detections,
                                 const std::map<DroneId, VioSample>& vio,
                                 const DroneStates& drones) const;

  const AssociationOptions& options() const { return options_; }

 private:
  AssociationOptions options_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_ASSOCIATION_H_
