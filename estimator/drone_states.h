// What drone k knows of every other drone: whether it is placed in k's VIO
// frame (initialized) and the alignment that places it there.
#ifndef SWARMFUSE_ESTIMATOR_DRONE_STATES_H_
#define SWARMFUSE_ESTIMATOR_DRONE_STATES_H_

#include <limits>
#include <map>
#include <optional>

#include "core/pose4.h"
#include "core/types.h"

namespace swarmfuse {

struct DroneState {
  bool initialized = false;
  Pose4 alignment;  // T_i: drone i's VIO frame → drone k's
  // Set when an initialization was dropped: the next one is a re-init.
  bool reinit_pending = false;
  // The z mirror of the alignment (AlignmentInitializer::TestMirror):
  // whether the data has resolved it, when it was last tested, and the
  // drone's distance to its mirror image then (∞ before the first test).
  struct Mirror {
    bool resolved = false;
    Time tested_at = -1e300;
    double distance_m = std::numeric_limits<double>::infinity();
  } mirror;
};

class DroneStates {
 public:
  explicit DroneStates(DroneId self) : self_(self) {}

  DroneId self() const { return self_; }
  // Drone k itself is always initialized, at the identity.
  bool IsInitialized(DroneId d) const {
    if (d == self_) return true;
    auto it = states_.find(d);
    return it != states_.end() && it->second.initialized;
  }
  std::optional<Pose4> Alignment(DroneId d) const {
    if (d == self_) return Pose4();
    auto it = states_.find(d);
    if (it == states_.end() || !it->second.initialized) return std::nullopt;
    return it->second.alignment;
  }
  bool AnyInitialized() const {
    bool any = false;
    for (const auto& [d, st] : states_) any |= st.initialized;
    return any;
  }
  // Creates the state of d on first use (never for drone k).
  DroneState& operator[](DroneId d) { return states_[d]; }
  std::map<DroneId, DroneState>& all() { return states_; }
  const std::map<DroneId, DroneState>& all() const { return states_; }

 private:
  DroneId self_;
  std::map<DroneId, DroneState> states_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_DRONE_STATES_H_
