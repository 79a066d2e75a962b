// HealthMonitor: notices when drone k's estimate of another drone is lost.
//
// Two checks after every solve. A drone whose ranges and detections the
// gates mostly refuse has drifted away from what it measures: gating against
// its estimate only keeps the corrections out, so the refused ones are let
// in again, ungated (robust losses still apply). And a drone whose raw
// (not robustified) residuals stay large for several solves has a wrong
// alignment: it is dropped from the window and initialized again.
#ifndef SWARMFUSE_ESTIMATOR_HEALTH_MONITOR_H_
#define SWARMFUSE_ESTIMATOR_HEALTH_MONITOR_H_

#include <map>
#include <utility>
#include <vector>

#include "estimator/alignment_initializer.h"
#include "estimator/drone_states.h"
#include "estimator/window.h"
#include "graph/sliding_window_graph.h"

namespace swarmfuse {

struct HealthOptions {
  // Re-initialize after `reinit_solves` consecutive solves whose normalized
  // cost of this drone's UWB/detection residuals exceeds this.
  double reinit_normalized_cost = 30.0;
  int reinit_solves = 3;
  // When at least lost_gated_fraction of a drone's ranges and detections in
  // the window (and at least lost_min_gated) were refused by the gates
  // (uwb_gate_m, detection_gate_chi2), its estimate has drifted away from
  // what it measures, and gating against it only keeps the corrections out:
  // the refused ones are then added ungated (robust losses still apply).
  // ≤ 0 disables.
  double lost_gated_fraction = 0.25;
  int lost_min_gated = 5;
};

// Fewer residuals than this say nothing about an alignment.
inline constexpr int kMinHealthResiduals = 5;

class HealthMonitor {
 public:
  HealthMonitor(HealthOptions options, InitSensors sensors);

  // Initialized drones whose window measurements the gates mostly refused
  // (measurements not in `graph`).
  std::vector<DroneId> LostDrones(const Window& window, const SlidingWindowGraph& graph,
                                  const DroneStates& drones) const;

  // Counts one solve of drone d with these raw errors (sum of normalized
  // squares, count). True when d has diverged and must be re-initialized.
  bool Diverged(DroneId d, std::pair<double, int> raw_errors);
  // A fresh (re-)initialization of d: its count starts again.
  void Reset(DroneId d) { bad_solves_[d] = 0; }

  const HealthOptions& options() const { return options_; }

 private:
  HealthOptions options_;
  InitSensors sensors_;
  std::map<DroneId, int> bad_solves_;  // consecutive bad solves
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_HEALTH_MONITOR_H_
