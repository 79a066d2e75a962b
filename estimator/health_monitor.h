// HealthMonitor: notices when drone k's estimate of another drone is lost.
//
// Two checks after every solve. A drone whose ranges and detections the
// gates mostly refuse has drifted away from what it measures: gating against
// its estimate only keeps the corrections out, so the refused ones are let
// in again, ungated (robust losses still apply). And a drone whose raw
// (not robustified) residuals stay large for several solves has a wrong
// alignment: it is dropped from the window and initialized again.
//
// Three fault detectors (issue 16), each reporting a HealthEvent:
// - VIO jump: the innovation test. A drone's newest keyframe pose, predicted
//   through its VIO from the current alignment, is checked against its new
//   ranges and detections: the shift δ of that position that they call for
//   (robust Gauss-Newton) is tested with χ²(3) against its covariance plus
//   the prediction's own uncertainty. A significant shift is a jump
//   candidate; the orchestrator locates the jump in the VIO stream
//   (estimator/vio_jump.h) and re-aligns the drone after it.
// - Silent stream: no VIO from a drone for silent_after_s.
// - Clock: a drone whose stamps arrive before their time on k's clock, or
//   whose least delay differs from the other drones' by clock_offset_warn_s.
#ifndef SWARMFUSE_ESTIMATOR_HEALTH_MONITOR_H_
#define SWARMFUSE_ESTIMATOR_HEALTH_MONITOR_H_

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/relative_estimator.h"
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

  // VIO jump innovation test: false-alarm probability of the χ²(3) test of
  // the position shift a drone's new measurements call for (≤ 0: off), and
  // the σ of the predicted position added to the shift's covariance (the
  // estimate is uncertain too).
  double jump_false_alarm = 1e-6;
  double jump_prediction_sigma_m = 0.2;
  // A jump is only repaired where the VIO stream has a step this far from
  // its own velocity's prediction (m), or turns this much in one step (rad).
  double jump_min_step_m = 0.3;
  double jump_min_step_yaw_rad = 0.2;
  // A drone with no VIO for this long is reported silent (≤ 0: off).
  double silent_after_s = 1.0;
  // Clock check over windows of clock_window_s: a drone whose messages
  // arrive more than clock_ahead_s before their stamps (k's clock), or whose
  // least delay differs from the median of the other drones' by more than
  // clock_offset_warn_s, is reported (≤ 0: off).
  double clock_window_s = 10.0;
  double clock_ahead_s = 0.005;
  double clock_offset_warn_s = 0.02;
};

// One measurement of drone d in the innovation test, as a function of a
// shift δ of d's newest position. A range: (‖a + δ − b‖ − range)/σ, a and b
// the two antennas at the current estimate. A detection: L·(e + J·δ), e its
// error at the current estimate, L its whitening.
struct InnovationRow {
  bool is_range = true;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double range = 0.0, sigma = 1.0;
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero(), L = Eigen::Matrix3d::Identity();
};

struct Innovation {
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();  // δ, in k's frame
  double chi2 = 0.0;                                // δᵀ(H⁻¹ + σ²I)⁻¹δ
  int rows = 0;
  bool significant = false;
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

  // The innovation test of one drone's newest measurements.
  Innovation TestInnovation(const std::vector<InnovationRow>& rows) const;

  // Drone d's newest VIO stamp at `now`: an event when it falls silent or
  // comes back.
  // (HealthEvent::observer is left for the caller.)
  std::optional<HealthEvent> CheckStream(DroneId d, Time latest_vio, Time now);
  // A message of `sender` stamped `stamp` reached k by k's time `now`.
  void OnArrival(DroneId sender, Time stamp, Time now);
  // Closes a clock window when due: one warning per drone and kind.
  std::vector<HealthEvent> CheckClocks(Time now);

  const HealthOptions& options() const { return options_; }

 private:
  HealthOptions options_;
  InitSensors sensors_;
  std::map<DroneId, int> bad_solves_;  // consecutive bad solves
  std::map<DroneId, bool> silent_;
  std::map<DroneId, double> least_delay_;  // in the current clock window
  std::map<DroneId, int> clock_samples_;
  Time clock_window_start_ = kUnknown;
  std::map<std::pair<DroneId, std::string>, bool> clock_warned_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_HEALTH_MONITOR_H_
