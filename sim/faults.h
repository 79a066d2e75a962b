// Faults a real swarm meets, injected into a clean log at replay time
// (docs/robustness.md), so that every fault is compared with the clean run
// of the same simulated flight. Sensor faults change the log (ApplyFaults);
// network faults are the link model's (sim/comm_model.h: loss, duplicates,
// reordering) and are only carried here.
#ifndef SWARMFUSE_SIM_FAULTS_H_
#define SWARMFUSE_SIM_FAULTS_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "core/swarm_log.h"

namespace swarmfuse::sim {

struct FaultOptions {
  // Network, per directed link: replaces the link's loss rate when set.
  std::optional<double> loss_rate;
  double duplicate_rate = 0.0;  // share of delivered messages that arrive twice
  double reorder_rate = 0.0;    // share held reorder_delay_ms longer
  double reorder_delay_ms = 100.0;

  // A drone lost in flight: from lost_at_s (since the log start; NaN = mid
  // flight) every row it sends or that involves it stops (VIO, ranges from
  // and to it, detections by and of it); with back_after_s > 0 they resume
  // that much later. Its ground truth stays, for scoring.
  std::optional<DroneId> lost_drone;
  double lost_at_s = kUnknown;
  double back_after_s = 0.0;

  // UWB non-line-of-sight: this share of ranges gets a positive error of
  // 0.3 m + Exponential(0.35 m), at most 1.5 m (the simulator's NLOS model),
  // on top of the scenario's own outliers.
  double uwb_outlier_rate = 0.0;
  // Detection false positives: per detection, with this probability one
  // more by the same observer at the same time, anywhere in the camera's
  // view (0.5–6 m), named like the scenario names its targets (anonymous, or
  // a wrong drone).
  double false_positive_rate = 0.0;
  // Clock offsets: every stamp of drone i (its VIO, the ranges it initiates,
  // its detections) is shifted by clock_offset_ms · (i/(n−1) − 1/2), so the
  // largest offset between two drones is clock_offset_ms.
  double clock_offset_ms = 0.0;

  // A VIO jump (vio_jump_m along the VIO frame's x axis) or a VIO reset (the
  // VIO restarts at the origin with zero yaw) of one drone at fault_at_s
  // (NaN = mid flight).
  std::optional<DroneId> vio_drone;
  double vio_jump_m = 0.0;
  bool vio_reset = false;
  double fault_at_s = kUnknown;

  bool Any() const;
  // The drone a fault acts on (lost or VIO fault), if any.
  std::optional<DroneId> FaultyDrone() const;
  // "loss 30%", "lost drone 4 at 30 s, back 20 s later", ...; "clean".
  std::string Describe() const;
};

// Throws std::invalid_argument for rates outside [0, 1], negative times, or
// a drone the log does not have.
void CheckFaultOptions(const FaultOptions& f, const SwarmLog& log);

// How far each drone's stamps run ahead of true time under clock_offset_ms
// (empty without a clock fault): a transport sends at true time.
std::map<DroneId, double> ClockShifts(const FaultOptions& f, const SwarmLog& log);

// When the faults start in log time (NaN when there is no timed fault):
// the lost drone's loss, else the VIO fault.
double FaultTime(const FaultOptions& f, const SwarmLog& log);

// The log with the sensor faults applied; the same (log, faults, seed)
// always gives the same result. Ground truth is unchanged.
SwarmLog ApplyFaults(const SwarmLog& clean, const FaultOptions& f, uint64_t seed);

}  // namespace swarmfuse::sim

#endif  // SWARMFUSE_SIM_FAULTS_H_
