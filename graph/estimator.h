// The relative state estimator of one drone k (Xu et al., ICRA 2020, stage 2).
//
// Drone k estimates the 4-DoF poses of every drone, at every keyframe of a
// sliding window, in its own VIO frame. Its own poses are held at its VIO
// (the gauge). Measurements reach it as BroadcastMessages, so a log replay
// and a network transport feed it identically.
//
// Per 100 Hz frame: every drone's VIO is interpolated to the frame time, the
// frame's ranges and detections are gathered, and the keyframe rules decide
// whether the frame joins the window. A keyframe adds one pose variable per
// drone (or, for a hovering drone with pruning on, reuses the previous one),
// VIO-motion factors between consecutive variables, and UWB and detection
// factors. Then the window is solved, the oldest keyframe is marginalized
// when the window is full, and the alignment of each drone's VIO frame to
// k's is refreshed for the 100 Hz prediction.
#ifndef SWARMFUSE_GRAPH_ESTIMATOR_H_
#define SWARMFUSE_GRAPH_ESTIMATOR_H_

#include <cmath>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "core/keys.h"
#include "core/relative_estimator.h"
#include "core/swarm_log.h"
#include "factors/detection_factor.h"
#include "factors/jacobian_mode.h"
#include "factors/loss.h"
#include "factors/pair_stack_factor.h"
#include "factors/stacked_factor.h"
#include "factors/vio_motion_factor.h"
#include "graph/sliding_window_graph.h"
#include "graph/vio_buffer.h"
#include "marginalization/first_estimates.h"
#include "marginalization/marginalize.h"

namespace swarmfuse {

struct KeyframeOptions {
  double td0_m = 0.4;  // keyframe when drone k moved this far
  double td1_m = 0.2;  // ... or this far with a detection by or of k
  // Also a keyframe after this long without one (0 = never). Lets a window
  // advance while drone k hovers and others move; not in the paper.
  double max_interval_s = 1.0;
  int window_size = 50;
  // Apply the motion rules to every drone, not only k (not in the paper).
  bool any_drone_motion = true;
  // Use measurements between keyframes too (not in the paper, which only
  // uses those of the keyframe's own frame): each is moved onto the keyframe
  // through the drones' VIO motion. At most this many per drone pair.
  bool use_intermediate_measurements = true;
  int max_ranges_per_pair = 4;
  int max_detections_per_pair = 2;
  double max_measurement_age_s = 1.0;  // older ones are dropped
};

struct HoverPruningOptions {
  bool enabled = false;
  double max_displacement_m = 0.02;  // VIO displacement since the variable's keyframe
  double max_yaw_change_rad = 0.05;
  // A merged variable spans at most this long (≤ 0: no limit). Measurements
  // are moved onto it through the drone's VIO motion since its keyframe, VIO
  // yaw drift included: over a long hover that drift, treated as motion,
  // turns into metres × radians of error. Not in the paper.
  double max_span_s = 3.0;
  // A merged variable of another drone also ends once drone k has moved this
  // far (VIO displacement, ≤ 0: no limit). The window lives in k's VIO frame,
  // whose drift grows with k's motion: a drone that hovers in the world then
  // moves in that frame, by ≈ 1 cm per 0.1 m that k flies. Not in the paper.
  double max_self_motion_m = 0.1;
  // A range between two hovering drones: kDrop discards it (default, the
  // paper's behaviour); kMerge adds its information to the existing factor
  // between the same two variables (a row of its measurement stack, or with
  // stack_measurements off, a weighted mean into the newest such range).
  enum class RangePolicy { kDrop, kMerge };
  RangePolicy range_policy = RangePolicy::kDrop;
};

struct InitializationOptions {
  double min_motion_m = 1.5;  // path of k and i together, within the window
  int min_ranges = 15;
  int min_detections = 3;
  int yaw_hypotheses = 8;      // evenly spaced over (−π, π]
  int translation_trials = 3;  // random starts per yaw hypothesis
  // Only try yaw near 0 (the original paper's small-yaw assumption).
  bool small_yaw_assumption = false;
  // Accept the best trial when 2·cost/residuals (robust) is below this.
  double max_normalized_cost = 1.0;
  // Reject when a distinct trial is nearly as good (cost below
  // ambiguity_ratio × the best). Two trials are distinct when they put the
  // drone more than distinct_position_m apart at any of its keyframes in the
  // window, or their yaws differ by more than distinct_yaw_rad. The yaw only
  // counts when the drone's own VIO positions in the window span at least
  // yaw_free_below_m: a drone that barely moves has a yaw that ranges cannot
  // see (it trades off with the translation), so trials that differ only
  // there are the same answer, not an ambiguity.
  double ambiguity_ratio = 1.3;
  double distinct_position_m = 0.5;
  double distinct_yaw_rad = 15.0 * M_PI / 180.0;
  double yaw_free_below_m = 0.3;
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
  // A rejected (ambiguous or costly) attempt is retried after this long.
  double retry_interval_s = 0.5;
  uint64_t seed = 1;
  // Optional height reference: o_d turns drone d's VIO z into a height shared
  // by all drones (z_d + o_d), e.g. from altimeters or a common take-off
  // floor. When both k and i have one, the alignment's z is known to be
  // o_i − o_k and the initialization holds it there with σ height_sigma_m.
  // Without it, drones that all move in horizontal planes leave a mirror
  // ambiguity (i above or below k) that ranges cannot resolve.
  std::map<DroneId, double> height_offsets;
  double height_sigma_m = 0.1;
};

struct EstimatorOptions {
  DroneId self = 0;
  double frame_rate_hz = 100.0;
  // Frames are built this long after their time so that broadcasts with
  // latency have arrived. Outputs stay real-time through the prediction.
  double frame_delay_s = 0.05;
  double max_vio_gap_s = 0.2;            // longest VIO gap interpolated over
  double max_vio_extrapolation_s = 0.1;  // for frames
  double max_prediction_extrapolation_s = 0.3;
  double prediction_rate_hz = 100.0;

  KeyframeOptions keyframes;
  HoverPruningOptions pruning;
  InitializationOptions init;
  SolverOptions solver;
  // Strategy (drop, schur, schur_fej) and its numerical settings.
  marginalization::MarginalizationOptions marginalization;
  JacobianMode jacobians = JacobianMode::kAnalytic;
  // One Ceres residual block per pair of variables, holding all ranges and
  // detections between them (factors/stacked_factor.h), each with its own
  // robust loss. false: one block per measurement, as the original system.
  bool stack_measurements = true;

  // Residual switches (ablations). With use_uwb off, ranges still serve the
  // initialization when init_uses_uwb is on: the paper's "Without UWB".
  bool use_uwb = true;
  bool init_uses_uwb = true;
  bool use_detections = true;

  double uwb_sigma_m = 0.1;  // when a range carries no std
  LossOptions uwb_loss{LossKind::kCauchy, 2.0};
  LossOptions detection_loss{LossKind::kHuber, 2.0};
  double uwb_gate_m = 0.6;            // after initialization; ≤ 0 disables
  double detection_gate_chi2 = 30.0;  // 3-DoF Mahalanobis²; ≤ 0 disables
  // σ of the predicted detection, added isotropically to the measurement's
  // covariance in the gate: the estimate is uncertain too. Without it a
  // drone whose estimate drifted by a few σ of the detection has every new
  // detection gated, and with a marginal prior the bias then stays.
  double detection_gate_prediction_sigma_m = 0.2;
  double anonymous_match_gate_m = 0.6;  // largest disparity of a matched detection
  VioNoiseOptions vio_noise;

  // Known geometry and calibration, typically from the log's meta.
  std::map<DroneId, std::vector<Eigen::Vector3d>> antennas;
  std::map<std::pair<DroneId, DroneId>, RangeCalibration> range_calibration;
};

// Copies antennas and range calibration from a log's meta.
void ApplyLogMeta(const LogMeta& meta, EstimatorOptions* options);

class SwarmEstimator : public RelativeEstimatorInterface {
 public:
  explicit SwarmEstimator(EstimatorOptions options);
  ~SwarmEstimator() override;

  DroneId self() const override { return options_.self; }
  std::string name() const override { return "swarmfuse"; }
  void OnMessage(const BroadcastMessage& msg) override;
  void Advance(Time now, std::vector<RelativeEstimate>* solves) override;
  void Predict(Time now, std::vector<RelativeEstimate>* out) const override;
  std::vector<InitEvent> TakeInitEvents() override;
  std::vector<SolveStats> TakeSolveStats() override;

  // Introspection for tests and benchmarks.
  bool IsInitialized(DroneId drone) const;
  // The alignment T_i: drone i's VIO frame → drone k's VIO frame.
  std::optional<Pose4> Alignment(DroneId drone) const;
  size_t NumKeyframes() const { return window_.size(); }
  KeyframeId NewestKeyframeId() const;
  // Times of the oldest and newest keyframe in the window ({0, 0} if empty).
  std::pair<Time, Time> WindowTimes() const {
    if (window_.empty()) return {0.0, 0.0};
    return {window_.front().t, window_.back().t};
  }
  const SlidingWindowGraph& graph() const { return graph_; }
  SlidingWindowGraph& mutable_graph() { return graph_; }
  const EstimatorOptions& options() const { return options_; }
  // Runs one solve of the current window now (benchmarks).
  SolveReport SolveNow();

 private:
  struct PoseVar {
    VariableKey key;
    VioSample vio;                          // the drone's VIO at the variable's own keyframe
    int refs = 0;                           // keyframes using it (more than one when merged)
    std::optional<Eigen::Vector3d> self_p;  // drone k's VIO position there
  };
  struct RangeMeas {
    DroneId a, b;
    double range_m, sigma_m, bias_m;
    Eigen::Vector3d arm_a, arm_b;  // antenna in the keyframe's yaw frame
    std::optional<FactorId> factor;
    bool pruned = false;
  };
  struct DetMeas {
    DroneId observer, target;
    Eigen::Vector3d z, offset;
    // Target's VIO motion from its variable's keyframe to the detection, in
    // its own yaw frame; rotated into the observer's frame when the factor is
    // made, with the estimated relative yaw.
    Eigen::Vector3d target_delta = Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov;
    std::optional<FactorId> factor;
  };
  struct Keyframe {
    KeyframeId id;
    Time t;
    std::map<DroneId, VioSample> vio;
    std::map<DroneId, VariableKey> var;
    std::map<DroneId, bool> hover;
    std::map<DroneId, std::optional<FactorId>> vio_factor;  // into this keyframe
    std::vector<RangeMeas> ranges;
    std::vector<DetMeas> detections;
    int unpruned_residuals = 0;
    int unpruned_variables = 0;
  };
  struct DroneState {
    bool initialized = false;
    Pose4 alignment;
    int bad_solves = 0;
    Time last_attempt = -1e18;
  };

  void ProcessFrame(Time tf, std::vector<RelativeEstimate>* solves);
  bool IsKeyframe(Time tf, const std::map<DroneId, VioSample>& vio,
                  const std::vector<Detection>& dets) const;
  void AddKeyframe(Time tf, std::map<DroneId, VioSample> vio, std::vector<UwbRange> ranges,
                   std::vector<Detection> dets);
  std::vector<Detection> ResolveAnonymous(const std::vector<Detection>& dets,
                                          const std::map<DroneId, VioSample>& vio) const;
  // Adds whatever factors of keyframe `kf` can go in (all drones initialized).
  void AddFactors(Keyframe& kf, bool gate);
  void AddVioFactor(Keyframe& kf, DroneId drone);
  void MergeRange(const Keyframe& kf, const RangeMeas& m);
  // Adds one range or detection between `a` and `b` (the measurement's own
  // order: i or observer first): its own factor, or with stack_measurements
  // one more row of the stack of that variable pair. Returns the factor.
  using Measurement = std::variant<UwbRangeMeasurement, DetectionMeasurement>;
  FactorId AddMeasurement(const Measurement& m, const VariableKey& a, const VariableKey& b);
  struct Stack;
  std::unique_ptr<ceres::CostFunction> StackCost(const Stack& st,
                                                 const std::vector<VariableKey>& keys) const;
  // Normalized squared errors (per scalar) of drone `d`'s measurements in
  // the graph, without robust loss: (sum, count).
  std::pair<double, int> RawErrors(DroneId d) const;
  Eigen::Vector3d DetectionZ(const DetMeas& m, const Pose4& observer, const Pose4& target) const;
  // Unwhitened errors (predicted − measured) at the current values: range
  // in m, detection in the observer's yaw frame.
  double RangeError(const Keyframe& kf, const RangeMeas& m) const;
  Eigen::Vector3d DetectionError(const Keyframe& kf, const DetMeas& m) const;
  // Rebuilds the costs of stacks that gained rows (once per AddFactors, not
  // once per measurement).
  void FlushStacks();
  // Forgets stacks whose factor left the graph (marginalized or removed
  // with a variable).
  void PruneStacks();
  // Every factor enters the graph here, so schur_fej can wrap it.
  FactorId AddGraphFactor(FactorKind kind, std::unique_ptr<ceres::CostFunction> cost,
                          std::unique_ptr<ceres::LossFunction> loss, std::vector<VariableKey> keys);
  bool Fej() const {
    return options_.marginalization.strategy == marginalization::MarginalizationStrategy::kSchurFej;
  }
  std::vector<UwbRange> Subsample(std::vector<UwbRange> all, Time tf, int n) const;
  std::vector<Detection> Subsample(std::vector<Detection> all, Time tf, int n) const;
  bool Ready(DroneId drone) const;  // initialized, or self
  Pose4 CurrentPose(const Keyframe& kf, DroneId drone) const;
  void TryInitialize(DroneId drone, Time t);
  void InstallDrone(DroneId drone, const Pose4& alignment);
  void UninstallDrone(DroneId drone);
  void Marginalize();
  void CheckHealth();
  void RefreshAlignments();
  void EmitSolve(const Keyframe& kf, std::vector<RelativeEstimate>* out) const;
  Eigen::Vector3d Antenna(DroneId d, int index) const;
  double RangeBias(DroneId a, DroneId b, double raw, double* scaled) const;

  EstimatorOptions options_;
  SlidingWindowGraph graph_;
  std::map<DroneId, VioBuffer> vio_;
  std::vector<UwbRange> pending_ranges_;
  std::vector<Detection> pending_detections_;
  std::vector<UwbRange> interval_ranges_;  // since the last keyframe
  std::vector<Detection> interval_detections_;
  std::deque<Keyframe> window_;
  std::map<VariableKey, PoseVar> vars_;
  std::set<DroneId> seen_;  // drones ever in the window
  std::map<DroneId, DroneState> drones_;
  std::optional<FactorId> prior_factor_;
  struct Stack {
    FactorId factor = 0;
    bool stale = false;  // rows added since its cost was built
    std::vector<PairStackFactor::Range> ranges;
    std::vector<PairStackFactor::Detection> detections;
  };
  // Measurement stacks by variable pair (smaller key first).
  std::map<std::pair<VariableKey, VariableKey>, Stack> stacks_;
  // One loss object per kind for all stack parts (losses are stateless):
  // fewer objects to chase through memory in every evaluation.
  std::shared_ptr<const ceres::LossFunction> uwb_part_loss_, detection_part_loss_;
  KeyframeId next_keyframe_id_ = 0;
  Time next_frame_t_ = -1.0;
  Time last_keyframe_t_ = -1e18;
  std::mt19937_64 rng_;
  std::vector<InitEvent> init_events_;
  std::vector<SolveStats> solve_stats_;
  // First estimates of the variables under the prior (schur_fej only).
  marginalization::FirstEstimates first_estimates_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_GRAPH_ESTIMATOR_H_
