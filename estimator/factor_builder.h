// FactorBuilder: turns a keyframe's measurements into graph factors.
//
// Measurements taken between keyframes are kept and, when the next keyframe
// comes, moved onto it through each drone's VIO motion from its variable's
// keyframe to the measurement (lever-arm form), at most a few per drone
// pair. Ranges are calibrated (per-pair bias and scale, antenna arms) and
// gated against the current estimate; so are detections (Mahalanobis², with
// the prediction's own σ). With stack_measurements every range and detection
// between the same two variables is one more row of one PairStackFactor.
// Measurements carry handles (MeasurementId): which are in the graph, and
// which stack links two variables, is asked of the graph.
#ifndef SWARMFUSE_ESTIMATOR_FACTOR_BUILDER_H_
#define SWARMFUSE_ESTIMATOR_FACTOR_BUILDER_H_

#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <unordered_map>
#include <utility>
#include <variant>
#include <vector>

#include "core/swarm_log.h"
#include "estimator/drone_states.h"
#include "estimator/frame_builder.h"
#include "estimator/health_monitor.h"
#include "estimator/height_tracker.h"
#include "estimator/keyframe_policy.h"
#include "estimator/window.h"
#include "factors/detection_factor.h"
#include "factors/height_factor.h"
#include "factors/jacobian_mode.h"
#include "factors/loss.h"
#include "factors/pair_stack_factor.h"
#include "factors/uwb_range_factor.h"
#include "factors/vio_motion_factor.h"
#include "graph/sliding_window_graph.h"

namespace swarmfuse {

struct FactorOptions {
  // Use measurements between keyframes too (not in the paper, which only
  // uses those of the keyframe's own frame): each is moved onto the keyframe
  // through the drones' VIO motion. At most this many per drone pair.
  bool use_intermediate_measurements = true;
  int max_ranges_per_pair = 4;
  int max_detections_per_pair = 2;
  double max_measurement_age_s = 1.0;  // older ones are dropped

  JacobianMode jacobians = JacobianMode::kAnalytic;
  // One Ceres residual block per pair of variables, holding all ranges and
  // detections between them (factors/pair_stack_factor.h), each with its own
  // robust loss. false: one block per measurement, as the original system.
  bool stack_measurements = true;

  // Residual switches (ablations).
  bool use_uwb = true;
  bool use_detections = true;

  double uwb_sigma_m = 0.1;  // when a range carries no std
  LossOptions uwb_loss{LossKind::kCauchy, 2.0};
  // The range loss only where a range is longer than predicted: a blocked
  // path lengthens a UWB range and never shortens it, so a short one is not
  // an outlier. Needs stack_measurements (a range's own Ceres block would take
  // a Ceres loss, which cannot see the residual's sign).
  bool uwb_loss_long_only = true;
  LossOptions detection_loss{LossKind::kHuber, 2.0};
  double uwb_gate_m = 0.6;            // after initialization; ≤ 0 disables
  double detection_gate_chi2 = 30.0;  // 3-DoF Mahalanobis²; ≤ 0 disables
  // σ of the predicted detection, added isotropically to the measurement's
  // covariance in the gate: the estimate is uncertain too. Without it a
  // drone whose estimate drifted by a few σ of the detection has every new
  // detection gated, and with a marginal prior the bias then stays.
  double detection_gate_prediction_sigma_m = 0.2;
  VioNoiseOptions vio_noise;
  // Downward range sensors (height_tracker.h).
  HeightOptions height;

  // Known geometry and calibration, typically from the log's meta.
  std::map<DroneId, std::vector<Eigen::Vector3d>> antennas;
  std::map<std::pair<DroneId, DroneId>, RangeCalibration> range_calibration;
};

class FactorBuilder {
 public:
  // The graph, window, drone states and frames are the estimator's; this
  // keeps references to them.
  FactorBuilder(DroneId self, FactorOptions options, HoverPruningOptions::RangePolicy range_policy,
                SlidingWindowGraph& graph, Window& window, const DroneStates& drones,
                const FrameBuilder& frames);
  FactorBuilder(const FactorBuilder&) = delete;
  FactorBuilder& operator=(const FactorBuilder&) = delete;

  // Keeps the measurements of every frame (with
  // use_intermediate_measurements), for the next keyframe, and its heights.
  void Collect(const Frame& frame);
  // The measurements a keyframe at `frame` gets: its own, or with
  // use_intermediate_measurements, at most a few per pair of everything
  // collected since the last keyframe.
  std::pair<std::vector<UwbRange>, std::vector<Detection>> TakeForKeyframe(Frame frame);

  // Moves ranges and detections onto `kf` (its variables assigned, not yet
  // in the window), calibrated, and counts what they would add unpruned.
  void MoveOnto(Keyframe& kf, const std::vector<UwbRange>& ranges,
                const std::vector<Detection>& detections);

  // A detection labelled late (by the initialization) onto keyframe `kf`,
  // with the observer's and target's VIO poses at its time.
  void MoveLateDetectionOnto(Keyframe& kf, const Detection& d, const Pose4& observer_vio,
                             const Pose4& target_vio);

  // Adds whatever factors of keyframe `kf` can go in (both drones ready),
  // gated against the current estimate when `gate`.
  void AddFactors(Keyframe& kf, bool gate);

  // Unwhitened errors (predicted − measured) at the current values: range
  // in m, detection in the observer's yaw frame.
  double RangeError(const Keyframe& kf, const RangeObservation& m) const;
  Eigen::Vector3d DetectionError(const Keyframe& kf, const DetectionObservation& m) const;
  // Normalized squared errors (per scalar) of drone `d`'s measurements in
  // the graph, without robust loss: (sum, count).
  std::pair<double, int> RawErrors(DroneId d) const;

  // The innovation test's rows of drone d: its raw ranges and detections
  // stamped after `after` with a drone that is placed, both drones predicted
  // at the stamp from their alignment and VIO.
  std::vector<InnovationRow> InnovationRows(const std::deque<UwbRange>& ranges,
                                            const std::deque<Detection>& detections, DroneId d,
                                            Time after) const;

  // Whether a measurement is in the graph.
  bool InGraph(MeasurementId id) const { return graph_.FactorOf(id).has_value(); }
  // Lets the ranges of `kf` involving drone d that the gate refused be tried
  // again (the estimate they were gated against is gone).
  static void ClearRefusals(Keyframe& kf, DroneId d);

  const FactorOptions& options() const { return options_; }
  const HeightTracker& heights() const { return heights_; }
  // The calibration of pair (a, b): its bias, and *scaled = scale · raw.
  double RangeBias(DroneId a, DroneId b, double raw, double* scaled) const;

 private:
  // A measurement as it went into the graph (a detection's z depends on the
  // estimate then).
  using Row = std::variant<RangeObservation, DetectionObservation>;
  using Pair = std::pair<VariableKey, VariableKey>;  // smaller key first

  void AddVioFactor(Keyframe& kf, DroneId drone);
  void AddRanges(Keyframe& kf, bool gate);
  void AddDetections(Keyframe& kf, bool gate);
  // The height samples of the variables kf made, and their factors.
  void MoveHeightsOnto(Keyframe& kf);
  void AddHeights(Keyframe& kf);
  void MergeRange(const Keyframe& kf, const RangeObservation& m);
  // Adds one range or detection between `a` and `b` (the measurement's own
  // order: i or observer first): its own factor, or with stack_measurements
  // one more row of the stack of that variable pair.
  void AddMeasurement(const Row& m, const VariableKey& a, const VariableKey& b);
  // The stack factor between the pair, if there is one.
  std::optional<FactorId> StackOf(const Pair& pair) const;
  // The stack of these rows, x_a being drone `first`'s pose.
  std::unique_ptr<ceres::CostFunction> StackCost(DroneId first,
                                                 const std::vector<MeasurementId>& rows) const;
  // Rebuilds the costs of stacks that gained rows (once per AddFactors, not
  // once per measurement).
  void FlushStacks();
  // The VIO motion of drone d from its variable's keyframe in kf to t, and
  // the rotation into its yaw frame at t.
  std::pair<Pose4, Eigen::Matrix3d> MotionTo(const Keyframe& kf, DroneId d, Time t) const;
  RangeObservation Calibrated(const Keyframe& kf, const UwbRange& r) const;
  DetectionObservation MovedOnto(const Keyframe& kf, const Detection& d) const;
  // `d` moved by the observer's VIO motion `dobs` from its variable to the
  // detection, with the target's motion `target_delta`.
  static DetectionObservation MovedBy(const Detection& d, const Pose4& dobs,
                                      const Eigen::Vector3d& target_delta);
  Eigen::Vector3d DetectionZ(const DetectionObservation& m, const Pose4& observer,
                             const Pose4& target) const;
  Eigen::Vector3d Antenna(DroneId d, int index) const;
  // Drone d at t: its alignment composed with its VIO there.
  std::optional<Pose4> PoseAt(DroneId d, Time t) const;
  bool Ready(DroneId d) const { return drones_.IsInitialized(d); }

  DroneId self_;
  FactorOptions options_;
  HoverPruningOptions::RangePolicy range_policy_;
  SlidingWindowGraph& graph_;
  Window& window_;
  const DroneStates& drones_;
  const FrameBuilder& frames_;
  HeightTracker heights_;
  std::vector<UwbRange> interval_ranges_;  // since the last keyframe
  std::vector<Detection> interval_detections_;
  MeasurementId next_measurement_ = 1;
  // The rows of every stack in the graph, forgotten when their factor leaves.
  std::unordered_map<MeasurementId, Row> rows_;
  // Rows added to existing stacks since their cost was built.
  std::map<Pair, std::vector<MeasurementId>> pending_;
  // One loss object per kind for all stack parts (losses are stateless):
  // fewer objects to chase through memory in every evaluation.
  std::shared_ptr<const ceres::LossFunction> uwb_part_loss_, detection_part_loss_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_FACTOR_BUILDER_H_
