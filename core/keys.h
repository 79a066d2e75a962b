// Stable identities of estimator variables and factors. Nothing in the
// public API names a variable by its memory address.
#ifndef SWARMFUSE_CORE_KEYS_H_
#define SWARMFUSE_CORE_KEYS_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "core/types.h"

namespace swarmfuse {

// Keyframe ids increase monotonically within one estimator and are never
// reused, so (drone, keyframe) stays unique across marginalization.
using KeyframeId = int64_t;

// The pose of `drone` at keyframe `keyframe`.
struct VariableKey {
  DroneId drone = 0;
  KeyframeId keyframe = 0;

  friend bool operator==(const VariableKey& a, const VariableKey& b) {
    return a.drone == b.drone && a.keyframe == b.keyframe;
  }
  friend bool operator!=(const VariableKey& a, const VariableKey& b) { return !(a == b); }
  // Ordered by keyframe first, so iteration runs oldest to newest.
  friend bool operator<(const VariableKey& a, const VariableKey& b) {
    return a.keyframe != b.keyframe ? a.keyframe < b.keyframe : a.drone < b.drone;
  }
  std::string ToString() const {
    return "x" + std::to_string(drone) + "@" + std::to_string(keyframe);
  }
};

// A factor's id within one graph; monotonically increasing, never reused.
using FactorId = uint64_t;

// A measurement's handle within one estimator (a range or detection moved
// onto a keyframe); never reused. Graph factors carry the handles of the
// measurements they hold, so that what is in the graph is asked of the
// graph, not mirrored.
using MeasurementId = uint64_t;

}  // namespace swarmfuse

template <>
struct std::hash<swarmfuse::VariableKey> {
  size_t operator()(const swarmfuse::VariableKey& k) const noexcept {
    return std::hash<int64_t>()(k.keyframe * 1315423911LL + k.drone);
  }
};

#endif  // SWARMFUSE_CORE_KEYS_H_
