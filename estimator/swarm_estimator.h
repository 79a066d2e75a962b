// The relative state estimator of one drone k (Xu et al., ICRA 2020, stage 2).
//
// Drone k estimates the 4-DoF poses of every drone, at every keyframe of a
// sliding window, in its own VIO frame. Its own poses are held at its VIO
// (the gauge). Measurements reach it as BroadcastMessages, so a log replay
// and a network transport feed it identically.
//
// SwarmEstimator only orchestrates; each rule lives in one component:
//   FrameBuilder         buffered messages → one Frame per tick
//   Association          anonymous detections → drone ids
//   KeyframePolicy       which frames are keyframes; which drones hover
//   FactorBuilder        measurements → calibrated, gated, stacked factors
//   AlignmentInitializer a new drone's VIO frame in k's
//   HealthMonitor        lost and diverged drones; VIO jumps (repaired
//                        with vio_jump.h), silent streams, clocks
//   SlidingWindowGraph   variables, factors, solve (graph/)
//   Marginalize          the oldest keyframe → a prior (marginalization/)
//   Telemetry            solve statistics and initialization events
// Per frame: build it, associate, and if it is a keyframe add its variables
// and factors, initialize the drones that can be, marginalize the oldest
// keyframe when the window is full, test for VIO jumps, solve, check
// health, and refresh the
// alignments that the 100 Hz prediction composes with each drone's VIO.
#ifndef SWARMFUSE_ESTIMATOR_SWARM_ESTIMATOR_H_
#define SWARMFUSE_ESTIMATOR_SWARM_ESTIMATOR_H_

#include <deque>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/relative_estimator.h"
#include "estimator/alignment_initializer.h"
#include "estimator/association.h"
#include "estimator/drone_states.h"
#include "estimator/factor_builder.h"
#include "estimator/frame_builder.h"
#include "estimator/health_monitor.h"
#include "estimator/joint_initializer.h"
#include "estimator/keyframe_policy.h"
#include "estimator/options.h"
#include "estimator/telemetry.h"
#include "estimator/window.h"
#include "graph/sliding_window_graph.h"

namespace swarmfuse {

class SwarmEstimator : public RelativeEstimatorInterface {
 public:
  explicit SwarmEstimator(EstimatorOptions options);
  ~SwarmEstimator() override;

  DroneId self() const override { return options_.self; }
  std::string name() const override { return "swarmfuse"; }
  void OnMessage(const BroadcastMessage& msg) override;
  void Advance(Time now, std::vector<RelativeEstimate>* solves) override;
  void Predict(Time now, std::vector<RelativeEstimate>* out) const override;
  std::vector<InitEvent> TakeInitEvents() override { return telemetry_.TakeInitEvents(); }
  std::vector<SolveStats> TakeSolveStats() override { return telemetry_.TakeSolveStats(); }
  std::vector<HealthEvent> TakeHealthEvents() override { return telemetry_.TakeHealthEvents(); }
  std::vector<DetectionLabel> TakeDetectionLabels() override;
  std::vector<Detection> TakeOutgoingDetections() override;
  const AssociationCounters& association_counters() const { return association_.counters(); }

  // Introspection for tests and benchmarks.
  bool IsInitialized(DroneId drone) const { return drones_.IsInitialized(drone); }
  // The alignment T_i: drone i's VIO frame → drone k's VIO frame.
  std::optional<Pose4> Alignment(DroneId drone) const { return drones_.Alignment(drone); }
  size_t NumKeyframes() const { return window_.size(); }
  KeyframeId NewestKeyframeId() const;
  // Times of the oldest and newest keyframe in the window ({0, 0} if empty).
  std::pair<Time, Time> WindowTimes() const;
  const SlidingWindowGraph& graph() const { return graph_; }
  const EstimatorOptions& options() const { return options_; }
  // Runs one solve of the current window now, recorded as any other.
  SolveReport SolveNow();
  // Benchmarks: sets free variables of the window (every key must be one)
  // and solves with other options, unrecorded; the window itself is left as
  // it was.
  void SetFreeValues(const std::map<VariableKey, Pose4>& values);
  SolveReport SolveWith(const SolverOptions& options);

 private:
  void ProcessFrame(Time tf, std::vector<RelativeEstimate>* solves);
  void AddKeyframe(Time tf, std::map<DroneId, VioSample> vio, const std::vector<UwbRange>& ranges,
                   const std::vector<Detection>& detections);
  // Gives every drone of `kf` its variable: a new one, or its previous one
  // when it hovers. Counts the variables and VIO factors pruning saves.
  void AssignVariables(Keyframe& kf);
  void TryInitialize(DroneId drone, Time t);
  // Queues this drone's anonymous detections of `raw` for broadcast, with the
  // labels `resolved` gave them (unlabelled ones only before k has placed
  // anyone).
  void QueueOutgoing(const std::vector<Detection>& raw, const std::vector<Detection>& resolved);
  // With exactly two seen drones unplaced, both at once (JointInitializer).
  void TryJointInitialize(Time t);
  // Places `drone` at r's alignment, its explained sightings attached.
  void Place(DroneId drone, Time t, const InitResult& r);
  // Anonymous detections no initialized drone explains, kept over the
  // window for the initialization (CandidateSighting).
  void KeepSightings(const Frame& frame, const std::vector<Detection>& unresolved);
  // The sightings an initialization explained, as detections on their keyframes.
  void AttachSightings(DroneId drone, const std::vector<size_t>& explained);
  // Drops the sightings `drone`'s new alignment explains (the attached ones
  // too): they are not another drone's.
  void ForgetExplained(DroneId drone, const Pose4& alignment);
  // The same for every placed drone with its current alignment: a sighting
  // kept before its drone was placed, or refined, is not another drone's.
  void ForgetPlacedSightings();
  void InstallDrone(DroneId drone, const Pose4& alignment);
  void UninstallDrone(DroneId drone);
  // Marginalizes the oldest keyframe out of the window (or drops it).
  void Marginalize();
  void CheckHealth();
  // For every placed drone (k too) with a step in its VIO: the innovation
  // test of its measurements since, and the repair of a confirmed jump.
  void CheckJumps(Time now);
  // The raw measurements of the last vio_history_s, for the innovation test.
  void KeepRecent(const Frame& frame);
  void RepairJump(DroneId d, const VioJump& jump);
  // Silent and returning streams, and clocks.
  void CheckStreams(Time now);
  void RefreshAlignments();
  // The z mirror test of every placed drone not yet resolved, when due.
  void TestMirrors(Time t);
  // Re-installs d at its mirror image, with the drones reflected with it.
  void FlipToMirror(Time t, DroneId d, const MirrorTest& test);
  // Whether drone d's estimates are flagged z-ambiguous.
  bool ZAmbiguous(DroneId d) const;
  // compute_slowdown > 0: the alignments of the solve just run become the
  // prediction's at now_ + F × its time; Publish makes those due by `now` so.
  void HoldBack(const SolveReport& r);
  void Publish(Time now);
  void EmitSolve(const Keyframe& kf, std::vector<RelativeEstimate>* out);
  // Sets the covariance of each of `out`'s estimates of keyframe kf.
  void AddCovariances(const Keyframe& kf, std::vector<RelativeEstimate>* out, size_t first);

  EstimatorOptions options_;
  SlidingWindowGraph graph_;
  Window window_;
  DroneStates drones_;
  FrameBuilder frames_;
  KeyframePolicy policy_;
  Association association_;
  FactorBuilder factors_;
  AlignmentInitializer initializer_;
  JointInitializer joint_;
  HealthMonitor health_;
  Telemetry telemetry_;
  std::set<DroneId> seen_;  // drones ever in the window
  std::vector<CandidateSighting> sightings_;
  std::vector<Detection> outgoing_;  // TakeOutgoingDetections
  // The newest calibrated range of each pair (lower id first), with its time:
  // it labels sightings.
  std::map<std::pair<DroneId, DroneId>, std::pair<Time, double>> latest_range_;
  KeyframeId next_keyframe_id_ = 0;
  std::map<DroneId, Time> examined_until_;  // the last VIO step tested, per drone
  std::deque<UwbRange> recent_ranges_;
  std::deque<Detection> recent_detections_;
  std::vector<std::pair<DroneId, Time>> arrivals_;  // since the last Advance
  Time now_ = 0.0;                                  // of the current Advance
  // compute_slowdown > 0: the alignments the prediction uses, and those of
  // solves still "running" on the modelled board, with when they finish.
  std::map<DroneId, Pose4> published_;
  std::deque<std::pair<Time, std::map<DroneId, Pose4>>> pending_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_SWARM_ESTIMATOR_H_
