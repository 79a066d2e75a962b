// AlignmentInitializer: places a new drone i in drone k's VIO frame.
//
// Drone i's poses are T ∘ V with V its VIO poses and T the unknown 4-DoF
// alignment of its VIO frame in k's. T is found from the window's ranges and
// detections between i and drones already placed, by a multi-start search:
// yaw hypotheses over the full circle (or, under the paper's small-yaw
// assumption, yaw 0 only) × random translation starts (one start at a
// detection when there is one), each a small Ceres solve with a Cauchy loss.
// The lowest cost wins, unless its normalized cost is too high or a distinct
// trial is nearly as good (ambiguous: wait for more data).
#ifndef SWARMFUSE_ESTIMATOR_ALIGNMENT_INITIALIZER_H_
#define SWARMFUSE_ESTIMATOR_ALIGNMENT_INITIALIZER_H_

#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "estimator/alignment_cost.h"
#include "estimator/drone_states.h"
#include "estimator/window.h"
#include "graph/sliding_window_graph.h"

namespace swarmfuse {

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
  // there are the same answer, not an ambiguity. Nor is a trial on the z
  // mirror of one counted, while the mirror test is on and the drone has no
  // height reference: it is placed, flagged z-ambiguous, and tested after.
  double ambiguity_ratio = 1.3;
  double distinct_position_m = 0.5;
  double distinct_yaw_rad = 15.0 * M_PI / 180.0;
  double yaw_free_below_m = 0.3;
  // A rejected (ambiguous or costly) attempt is retried after this long.
  double retry_interval_s = 0.5;
  uint64_t seed = 1;
  // Ranges serve the initialization even when use_uwb is off: the paper's
  // "Without UWB".
  bool uses_uwb = true;
  // Optional height reference: o_d turns drone d's VIO z into a height shared
  // by all drones (z_d + o_d), e.g. from altimeters or a common take-off
  // floor. When both k and i have one, the alignment's z is known to be
  // o_i − o_k and the initialization holds it there with σ height_sigma_m.
  // Without it, drones that all move in horizontal planes leave a mirror
  // ambiguity (i above or below k) that ranges cannot resolve.
  std::map<DroneId, double> height_offsets;
  double height_sigma_m = 0.1;
  // The z mirror of a placed drone is resolved once the window's ranges,
  // detections and height reference fit its mirror image (it and the drones
  // not yet resolved reflected through k's mean height, then refitted) worse
  // than its alignment by mirror_min_cost_gap: 10.83/2, χ²₁ at 99.9% in the
  // trials' cost units. Until then its estimates are flagged z-ambiguous.
  // Tested every mirror_check_interval_s per drone (< 0: never, no flags).
  double mirror_check_interval_s = 2.0;
  double mirror_min_cost_gap = 5.41;
  // Not flagged while the drone's mirror image lies closer than this to its
  // estimate (MirrorTest::mirror_distance_m): the mirror image is the drone
  // itself (ground robots, all at z = 0).
  double mirror_min_separation_m = 0.01;
  // When the mirror image fits better by mirror_min_cost_gap, the drone and
  // the others reflected with it are re-installed there (health event
  // "z_mirror_flip"); not with a height reference, which holds the side.
  bool mirror_flip = true;
  // Anonymous detections that no placed drone explains (CandidateSighting)
  // join the trials with the robust loss, when they can only be of the
  // drone being placed: they seed translation starts and break the
  // ambiguities ranges leave (a mirror, a yaw). They do not count in the
  // normalized cost (boxes of no drone are in them).
  bool use_sightings = true;
  // With several unplaced drones a sighting by k could be of, its distance
  // picks one: it agrees within sighting_range_gate_m with k's UWB range to
  // that drone (at most sighting_range_age_s from the sighting) and is
  // nearer to it than to the range of every other candidate by
  // sighting_range_margin_m. A candidate without a recent range leaves the
  // sighting unlabelled. The drone's own sightings are used only when k is
  // the one drone they can be of: k cannot check which other drone they saw.
  double sighting_range_gate_m = 0.4;
  double sighting_range_margin_m = 0.3;
  double sighting_range_age_s = 0.2;
  // The best trial must explain this share of the sightings it used (χ²
  // 99%), and the ones it explains count in the normalized cost.
  double min_sighting_inlier_share = 0.5;
  // At most this many, evenly spread over the window (each is a residual of
  // every trial).
  int max_sightings = 80;
  // This many labelled sightings start an attempt even before the ranges
  // alone would (min_ranges, min_motion_m).
  int min_sightings = 10;
  // With exactly two drones left unplaced, place them together when neither
  // can be placed alone (estimator/joint_initializer.h): each sighting is of
  // whichever drone explains it best. joint_candidates alignments of each
  // (the best distinct single-drone trials) seed the joint fits.
  bool joint_pairs = true;
  int joint_candidates = 4;
  // Random starts per yaw hypothesis of those single-drone trials: more than
  // translation_trials, since the sightings of both drones are in them.
  int joint_translation_trials = 8;
};

// An anonymous detection that no initialized drone explains: maybe a
// sighting of a drone not yet initialized (estimator/association.h), with
// every drone's VIO pose at its time.
struct CandidateSighting {
  Time t = 0.0;
  DroneId observer = 0;
  Eigen::Vector3d z = Eigen::Vector3d::Zero();  // in the observer's yaw-aligned frame
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();
  std::map<DroneId, Pose4> vio;
  // The observer's recent UWB range to each drone (calibrated), where it has one.
  std::map<DroneId, double> range;
};

// Which measurements the estimator uses at all.
struct InitSensors {
  bool ranges = true;
  bool detections = true;
};

// The z mirror test of a placed drone (AlignmentInitializer::TestMirror).
struct MirrorTest {
  Pose4 here;             // its alignment, refitted to the window
  Pose4 mirror;           // the mirror image's, refitted
  double cost_gap = 0.0;  // cost(mirror) − cost(here); > 0 when the data prefers `here`
  // The z offsets of the other drones reflected with it.
  std::map<DroneId, double> partner_z_shift;
  // 2 max |z − z_k| over the window's keyframes: how far the drone's mirror
  // image may lie from its estimate (0 for drones at k's height throughout,
  // e.g. ground robots; not for one crossing k's height).
  double mirror_distance_m = 0.0;
  // A height reference holds the drone's z in the test (KnownZ): the side
  // is its to say, and a flip would only undo the window solve's z.
  bool height_referenced = false;
};

struct InitResult {
  Pose4 alignment;
  double normalized_cost = 0.0;
  // Indices of the sightings the alignment explains: now detections of the
  // drone, which the estimator puts on their keyframes.
  std::vector<size_t> explained;
};

class AlignmentInitializer {
 public:
  AlignmentInitializer(DroneId self, InitializationOptions options, InitSensors sensors);

  // The alignment of `drone` from the window's measurements between it and
  // drones already placed (their values in `graph`), or nullopt: too early
  // after a rejected attempt, too few constraints, too costly or ambiguous.
  // Of `sightings`, those that can only be of `drone` (or clutter) are
  // used: by k or by `drone`, and labelled by their range when several
  // unplaced drones could have been seen (sighting_range_gate_m).
  // Sightings of a drone that has not moved start nothing unless the drone
  // itself saw k: its yaw would be a guess.
  std::optional<InitResult> TryAlignment(DroneId drone, Time t, const Window& window,
                                         const SlidingWindowGraph& graph, const DroneStates& drones,
                                         const std::vector<CandidateSighting>& sightings = {});

  // Every sighting between k and `drone` that alignment T explains (χ²
  // 99%), by index: once `drone` is placed, they are no drone's unknown.
  std::vector<size_t> ExplainedBy(DroneId drone, const Pose4& T,
                                  const std::vector<CandidateSighting>& sightings) const;

  // The z mirror test of placed `drone` at alignment T, on the window's
  // ranges and detections between it and other placed drones (and the height
  // reference): its fit against that of the mirror image, in which it and
  // the `unresolved` drones are reflected through k's mean height. nullopt
  // when it has no such measurement.
  std::optional<MirrorTest> TestMirror(DroneId drone, const Pose4& T, const Window& window,
                                       const SlidingWindowGraph& graph, const DroneStates& drones,
                                       const std::set<DroneId>& unresolved) const;

  // Each drone's floor height in its own VIO frame, measured by its
  // downward range sensor (HeightTracker): they serve as height_offsets
  // where those give none.
  void SetMeasuredFloors(std::map<DroneId, double> floors) { floors_ = std::move(floors); }

  const InitializationOptions& options() const { return options_; }
  DroneId self() const { return self_; }
  // Whether ranges serve the initialization.
  bool UsesRanges() const { return sensors_.ranges || options_.uses_uwb; }

  // Up to max_n distinct alignments of `drone`, best first: the trials on
  // the window's ranges and detections with placed drones and every sighting
  // by k that could be of it (JointInitializer's starts).
  std::vector<Pose4> CandidateAlignments(DroneId drone, const Window& window,
                                         const SlidingWindowGraph& graph, const DroneStates& drones,
                                         const std::vector<CandidateSighting>& sightings,
                                         size_t max_n);
  // Whether alignments a and b put `drone` in distinct places over the
  // window (Hypotheses' test).
  bool DistinctPlacements(DroneId drone, const Pose4& a, const Pose4& b,
                          const Window& window) const;
  // Whether `drone` moved enough in the window for its yaw to be seen.
  bool YawObservable(DroneId drone, const Window& window) const;
  // The KnownZ constraint on the alignment, or null.
  std::unique_ptr<ceres::CostFunction> HeightPrior(DroneId drone) const;

 private:
  struct Constraints;
  struct Trial {
    Pose4 T;
    double cost;       // with the sightings: ranks the trials
    double base_cost;  // without them: the normalized cost
  };

  // z_shift: added to the z of those partners' poses.
  Constraints Gather(DroneId drone, const Window& window, const SlidingWindowGraph& graph,
                     const DroneStates& drones, std::map<DroneId, double> z_shift = {}) const;
  // MirrorTest::mirror_distance_m of drone d.
  double MirrorDistance(DroneId d, const Window& window, const SlidingWindowGraph& graph) const;
  // The mean z of drone d's poses in the window (NaN without any).
  static double MeanZ(DroneId d, const Window& window, const SlidingWindowGraph& graph);
  void GatherRanges(DroneId drone, const Keyframe& kf, const Pose4& V,
                    const SlidingWindowGraph& graph, const DroneStates& drones,
                    Constraints* c) const;
  void GatherDetections(DroneId drone, const Keyframe& kf, const Pose4& V,
                        const SlidingWindowGraph& graph, const DroneStates& drones,
                        Constraints* c) const;
  void GatherSightings(DroneId drone, const std::vector<CandidateSighting>& sightings,
                       const std::vector<size_t>& usable, Constraints* c) const;
  // Whether sighting `s` is one between k and `drone` (by either), with
  // both drones' VIO.
  bool Connects(const CandidateSighting& s, DroneId drone) const;
  // Whether `s` connects k and `drone` and no other drone it could be of is
  // left: by k, drones placed were tried by the association; else its range
  // must single the target out.
  bool OnlyOf(const CandidateSighting& s, DroneId drone, const DroneStates& drones) const;
  // The indices of the sightings OnlyOf `drone`.
  std::vector<size_t> Usable(DroneId drone, const std::vector<CandidateSighting>& sightings,
                             const DroneStates& drones) const;
  // The χ² of sighting `s` of `drone` under alignment T; nullopt unless
  // Connects(s, drone).
  std::optional<double> SightingChi2(const CandidateSighting& s, DroneId drone,
                                     const Pose4& T) const;
  // The usable sightings T explains (χ² 99%), by index.
  std::vector<size_t> ExplainedSightings(DroneId drone, const Pose4& T,
                                         const std::vector<CandidateSighting>& sightings,
                                         const std::vector<size_t>& usable) const;
  // The sightings of the subsample in `c` that T explains, and their
  // (robust) cost.
  std::pair<std::vector<size_t>, double> SightingInliers(
      DroneId drone, const Constraints& c, const Pose4& T,
      const std::vector<CandidateSighting>& sightings) const;
  // translation_trials < 0: options_.translation_trials.
  std::vector<Trial> RunTrials(DroneId drone, const Constraints& c, const Window& window,
                               int translation_trials = -1);
  // A half-space of the alignment's z: T.z ≤ z when `below`, else ≥ z.
  struct ZBound {
    double z;
    bool below;
  };
  // One trial: the robust fit of the alignment [x, y, z, ψ] from x.
  static Trial SolveTrial(const Constraints& c, std::array<double, 4> x,
                          ceres::CostFunction* height_prior,
                          std::optional<ZBound> z_bound = std::nullopt);
  // Runs the trials on `c` and returns the best one if it passes every test
  // (and its alignment in *best, whether it passes or not).
  std::optional<InitResult> Accept(DroneId drone, const Constraints& c, const Window& window,
                                   const std::vector<CandidateSighting>& sightings,
                                   const std::vector<size_t>& usable, Pose4* best = nullptr);
  // Whether a and b put the drone (its VIO poses V_window) in different
  // places: distinct_position_m apart, or distinct_yaw_rad when yaw_counts
  // (it moved: computed once by the caller, not per pair of trials).
  bool Distinct(const Pose4& a, const Pose4& b, const std::vector<Pose4>& V_window,
                bool yaw_counts) const;
  // T.z from the height reference (height_offsets, else the measured
  // floors), when both k and `drone` have one.
  std::optional<double> KnownZ(DroneId drone) const;
  // The drone's VIO poses at its keyframes in the window.
  static std::vector<Pose4> WindowVio(DroneId drone, const Window& window);
  // The z mirror of an alignment T, the drone (its WindowVio V_window)
  // reflected through k's mean height in the window as TestMirror's
  // hypothesis is: T.z ↦ MirrorZ − T.z (a yaw leaves z alone). nullopt
  // without keyframes of both.
  std::optional<double> MirrorZ(const std::vector<Pose4>& V_window, const Window& window) const;
  // The best trial and each trial distinct from those before it with a cost
  // within ambiguity_ratio of the best: more than one means ambiguous.
  std::vector<size_t> Hypotheses(DroneId drone, const std::vector<Trial>& trials,
                                 const Window& window) const;

  DroneId self_;
  InitializationOptions options_;
  InitSensors sensors_;
  std::mt19937_64 rng_;
  std::map<DroneId, Time> last_attempt_;
  std::map<DroneId, double> floors_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_ALIGNMENT_INITIALIZER_H_
