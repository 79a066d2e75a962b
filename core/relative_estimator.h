// The interface every relative estimator implements, so that the replay
// runner, the evaluation and a network transport treat the proposed method
// and the baselines the same way.
#ifndef SWARMFUSE_CORE_RELATIVE_ESTIMATOR_H_
#define SWARMFUSE_CORE_RELATIVE_ESTIMATOR_H_

#include <optional>
#include <string>
#include <vector>

#include "core/messages.h"
#include "core/pose4.h"

namespace swarmfuse {

// ^{b_k}P_i: the pose of drone `target` in the yaw-aligned body frame of
// drone `observer` (x forward along the heading, z up), at time t.
struct RelativeEstimate {
  enum class Kind { kSolve, kPrediction };
  Time t = 0.0;
  DroneId observer = 0;
  DroneId target = 0;
  Pose4 pose;
  Kind kind = Kind::kPrediction;
  // The marginal covariance of `pose` in its ⊞ tangent [x, y, z, ψ] (m², rad²),
  // when the estimator computes one (solve outputs, on request).
  std::optional<Matrix4> covariance;
  // The data cannot yet tell `target` above `observer` from its mirror image
  // below (or the reverse): drones ranging in horizontal planes. x, y and ψ
  // are estimated; z is one of two values.
  bool z_ambiguous = false;
};

// A drone's initialization (or re-initialization) of another drone.
// A fault the estimator of `observer` noticed in drone `drone`'s data.
struct HealthEvent {
  Time t = 0.0;
  DroneId observer = 0;
  DroneId drone = 0;
  std::string kind;    // vio_jump, silent, back, clock_ahead, clock_offset
  double value = 0.0;  // the jump (m), the last VIO stamp (s), the offset (s)
  std::string message;
};

struct InitEvent {
  Time t = 0.0;
  DroneId observer = 0;
  DroneId target = 0;
  bool reinit = false;  // true when a previous initialization was dropped
  double normalized_cost = 0.0;
};

// One solve of an estimator, for timing studies.
struct SolveStats {
  Time t = 0.0;
  DroneId observer = 0;
  double solve_ms = 0.0;
  int iterations = 0;
  int residuals_before_pruning = 0;
  int residuals = 0;
  int variables_before_pruning = 0;
  int variables = 0;
  int keyframes = 0;
};

// How the estimator of `estimator` labelled one anonymous detection (a
// frontend track's box): the drone it matched, or kAnonymousDrone when it
// refused it (no drone within the gate). Scored against the renderer's
// truth for the wrong-label rate (eval/labels.h).
struct DetectionLabel {
  DroneId estimator = 0;
  Time t = 0.0;
  DroneId observer = 0;
  int track_id = -1;
  DroneId label = kAnonymousDrone;
  bool kept = false;  // the track's earlier label, still within the gate
};

class RelativeEstimatorInterface {
 public:
  virtual ~RelativeEstimatorInterface() = default;
  virtual DroneId self() const = 0;
  // A message that reached this drone (its own sensors or a broadcast). Must
  // only be called with messages whose arrival time is ≤ the next `now`.
  virtual void OnMessage(const BroadcastMessage& msg) = 0;
  // Advance to time `now`, running whatever estimation is due. Appends the
  // outputs of any solve (kind kSolve) to `solves`.
  virtual void Advance(Time now, std::vector<RelativeEstimate>* solves) = 0;
  // Real-time estimate of every drone this estimator tracks, at `now`.
  virtual void Predict(Time now, std::vector<RelativeEstimate>* out) const = 0;
  virtual std::vector<InitEvent> TakeInitEvents() { return {}; }
  virtual std::vector<SolveStats> TakeSolveStats() { return {}; }
  // Faults the estimator noticed (VIO jumps, silent streams, clocks).
  virtual std::vector<HealthEvent> TakeHealthEvents() { return {}; }
  virtual std::vector<DetectionLabel> TakeDetectionLabels() { return {}; }
  // This drone's anonymous detections as it broadcasts them, since the last
  // call: with the label its ID matching gave, or still anonymous. A
  // transport that sends these (in place of the raw ones) lets the others
  // use the observer's labels as given. Empty when the estimator does not
  // label its detections.
  virtual std::vector<Detection> TakeOutgoingDetections() { return {}; }
  virtual std::string name() const = 0;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_CORE_RELATIVE_ESTIMATOR_H_
