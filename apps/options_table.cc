#include "apps/options_table.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <type_traits>
#include <utility>

namespace swarmfuse::apps {
namespace {

// The values a number may take, for people and for the check.
struct Range {
  std::string text;
  std::function<bool(double)> ok;
};

Range Any() {
  return {"any", [](double) { return true; }};
}
Range Above(double lo) {
  return {fmt::format("> {}", lo), [lo](double v) { return v > lo; }};
}
Range AtLeast(double lo) {
  return {fmt::format("≥ {}", lo), [lo](double v) { return v >= lo; }};
}
Range Closed(double lo, double hi) {
  return {fmt::format("[{}, {}]", lo, hi), [lo, hi](double v) { return v >= lo && v <= hi; }};
}
Range HalfOpen(double lo, double hi) {
  return {fmt::format("[{}, {})", lo, hi), [lo, hi](double v) { return v >= lo && v < hi; }};
}

std::string Yaml(double v) { return fmt::format("{}", v); }
std::string Yaml(int v) { return std::to_string(v); }
std::string Yaml(uint64_t v) { return std::to_string(v); }
std::string Yaml(bool v) { return v ? "true" : "false"; }

// The member an option sets, in a config.
#define SF_MEMBER(expr) \
  [](RunConfig & c) -> auto& { return c.expr; }

// A number, integer or boolean option.
template <typename Get>
Option Scalar(std::string path, Get get, Range range, std::string doc) {
  using T = std::remove_reference_t<decltype(get(std::declval<RunConfig&>()))>;
  Option o;
  o.path = std::move(path);
  o.valid = std::is_same_v<T, bool> ? "true | false" : range.text;
  o.doc = std::move(doc);
  o.value = [get](const RunConfig& c) { return Yaml(get(const_cast<RunConfig&>(c))); };
  o.check = [get, range](const RunConfig& c) -> std::string {
    if constexpr (std::is_same_v<T, bool>) {
      return "";
    } else {
      const double v = static_cast<double>(get(const_cast<RunConfig&>(c)));
      return range.ok(v) ? "" : "must be " + range.text;
    }
  };
  o.read = [get, check = o.check](const io::YamlField& f, RunConfig* c) {
    T v{};
    if (!f.Read(&v)) return;
    get(*c) = v;
    const std::string why = check(*c);
    if (!why.empty()) f.Fail(fmt::format("{}, got {}", why, f.Text()));
  };
  return o;
}

// An option given by name: `parse` throws std::invalid_argument naming the
// valid names; `name` gives a value's name.
template <typename Get, typename Parse, typename Name>
Option Named(std::string path, Get get, Parse parse, Name name, std::string valid,
             std::string doc) {
  Option o;
  o.path = std::move(path);
  o.valid = std::move(valid);
  o.doc = std::move(doc);
  o.value = [get, name](const RunConfig& c) {
    return std::string(name(get(const_cast<RunConfig&>(c))));
  };
  o.check = [](const RunConfig&) { return std::string(); };
  o.read = [get, parse](const io::YamlField& f, RunConfig* c) {
    const std::string s = f.String();
    try {
      get(*c) = parse(s);
    } catch (const std::invalid_argument& e) {
      f.Fail(e.what());
    }
  };
  return o;
}

std::string ParseMethod(std::string_view m) {
  if (m == "swarmfuse" || m == "paper" || m == "vio_only" || m == "ekf") return std::string(m);
  throw std::invalid_argument("expected swarmfuse, paper, vio_only or ekf, got '" + std::string(m) +
                              "'");
}
std::string MethodName(const std::string& m) { return m; }

// estimator.init.height_offsets: drone id → metres.
Option HeightOffsets(std::string doc) {
  Option o;
  o.path = "estimator.init.height_offsets";
  o.valid = "{drone: m, ...}";
  o.doc = std::move(doc);
  o.value = [](const RunConfig& c) {
    std::string out;
    for (const auto& [d, h] : c.estimator.init.height_offsets) {
      out += fmt::format("{}{}: {}", out.empty() ? "" : ", ", d, Yaml(h));
    }
    return "{" + out + "}";
  };
  o.check = [](const RunConfig&) { return std::string(); };
  o.read = [](const io::YamlField& f, RunConfig* c) {
    if (!f.IsMap()) f.Fail("expected a mapping {drone: m, ...}");
    f.ExpectUniqueKeys();
    std::map<DroneId, double> offsets;
    for (const auto& [key, value] : f.Entries()) {
      uint64_t d = 0;
      if (!key.Read(&d) || d > std::numeric_limits<DroneId>::max()) key.Fail("expected a drone id");
      offsets[static_cast<DroneId>(d)] = value.Double();
    }
    c->estimator.init.height_offsets = std::move(offsets);
  };
  return o;
}

template <typename Get>
void AddLoss(std::vector<Option>* t, const std::string& path, Get get, const std::string& what) {
  t->push_back(Named(
      path + ".kind", [get](RunConfig & c) -> auto& { return get(c).kind; }, ParseLossKind,
      LossKindName, "none | huber | cauchy", "robust loss of the " + what));
  t->push_back(Scalar(
      path + ".scale", [get](RunConfig & c) -> auto& { return get(c).scale; }, Above(0),
      "whitened-residual norm (in σ) where the " + what + " loss turns robust"));
}

void AddRunOptions(std::vector<Option>* t) {
  t->push_back(Named("method", SF_MEMBER(method), ParseMethod, MethodName,
                     "swarmfuse | paper | vio_only | ekf",
                     "the estimator: proposed, the original system, or a baseline "
                     "(docs/baselines.md)"));
  t->push_back(
      Scalar("threads", SF_MEMBER(threads), AtLeast(1), "estimators replayed in parallel"));
  t->push_back(Scalar("prediction_hz", SF_MEMBER(prediction_hz), Above(0),
                      "rate of the real-time output (VIO composed with the optimized alignment)"));
  t->push_back(Scalar("oracle.start_heights", SF_MEMBER(oracle.start_heights), Any(),
                      "ground truth: each drone's true start height, as "
                      "estimator.init.height_offsets (swarmfuse, paper) or the EKF's heights; "
                      "results mark the rows that use it"));
  t->push_back(Scalar("oracle.start_alignments", SF_MEMBER(oracle.start_alignments), Any(),
                      "ground truth: each pair's true start alignment (vio_only needs it); "
                      "results mark the rows that use it"));
  t->push_back(Scalar("oracle.detection_labels", SF_MEMBER(oracle.detection_labels), Any(),
                      "ground truth: anonymous frontend detections get the drone the renderer "
                      "drew (detection_truth.csv); results mark the rows that use it"));
  t->push_back(Scalar("comm.enabled", SF_MEMBER(use_comm_model), Any(),
                      "broadcasts go through the link model (sim/comm_model.h); false: every "
                      "message arrives at once"));
  t->push_back(Scalar("comm.loss_rate", SF_MEMBER(comm.link.loss_rate), Closed(0, 1),
                      "probability a broadcast is lost"));
  t->push_back(Scalar("comm.latency_ms", SF_MEMBER(comm.link.latency_ms), AtLeast(0),
                      "mean delay of a broadcast"));
  t->push_back(Scalar("comm.jitter_ms", SF_MEMBER(comm.link.jitter_ms), AtLeast(0),
                      "σ of the delay (packets may overtake each other)"));
  t->push_back(Scalar("comm.seed", SF_MEMBER(comm_seed), Any(), "seed of the link model"));
}

void AddFrameOptions(std::vector<Option>* t) {
  const std::string e = "estimator.";
  t->push_back(
      Scalar(e + "frame_rate_hz", SF_MEMBER(estimator.frames.rate_hz), Above(0), "frame tick"));
  t->push_back(Scalar(e + "frame_delay_s", SF_MEMBER(estimator.frames.delay_s), AtLeast(0),
                      "frames are built this late, so that broadcasts have arrived; outputs "
                      "stay real-time through the prediction"));
  t->push_back(Scalar(e + "frame_join_margin_s", SF_MEMBER(estimator.frames.join_margin_s),
                      AtLeast(0),
                      "a measurement joins a frame when stamped at most 1.5 frame periods plus "
                      "this before it; older ones are dropped"));
  t->push_back(Scalar(e + "vio_history_s", SF_MEMBER(estimator.frames.vio_history_s), Above(0),
                      "VIO kept per drone behind the newest frame: measurements of the last "
                      "keyframe interval are moved onto the keyframe through it"));
  t->push_back(Scalar(e + "max_vio_gap_s", SF_MEMBER(estimator.frames.max_vio_gap_s), AtLeast(0),
                      "longest VIO gap interpolated over"));
  t->push_back(Scalar(e + "max_vio_extrapolation_s",
                      SF_MEMBER(estimator.frames.max_vio_extrapolation_s), AtLeast(0),
                      "VIO extrapolated this far for a frame"));
  t->push_back(Scalar(e + "max_prediction_extrapolation_s",
                      SF_MEMBER(estimator.frames.max_prediction_extrapolation_s), AtLeast(0),
                      "the prediction extrapolates a drone's VIO this far"));
}

void AddKeyframeOptions(std::vector<Option>* t) {
  const std::string k = "estimator.keyframes.";
  t->push_back(Scalar(k + "td0_m", SF_MEMBER(estimator.keyframes.td0_m), Above(0),
                      "a keyframe when a drone moved this far..."));
  t->push_back(Scalar(k + "td1_m", SF_MEMBER(estimator.keyframes.td1_m), Above(0),
                      "...or this far with a detection involving it (≤ td0_m)"));
  t->push_back(Scalar(k + "max_interval_s", SF_MEMBER(estimator.keyframes.max_interval_s),
                      AtLeast(0),
                      "also a keyframe after this long without one (0: never); lets the window "
                      "advance while drone k hovers"));
  t->push_back(Scalar(k + "window_size", SF_MEMBER(estimator.keyframes.window_size), AtLeast(2),
                      "keyframes in the sliding window"));
  t->push_back(Scalar(k + "any_drone_motion", SF_MEMBER(estimator.keyframes.any_drone_motion),
                      Any(), "the motion rules apply to every drone (paper: drone k only)"));
  t->push_back(Scalar(k + "use_intermediate_measurements",
                      SF_MEMBER(estimator.factors.use_intermediate_measurements), Any(),
                      "use ranges and detections between keyframes too, moved onto the keyframe "
                      "through the VIO (paper: the keyframe's own only)"));
  t->push_back(Scalar(k + "max_ranges_per_pair", SF_MEMBER(estimator.factors.max_ranges_per_pair),
                      AtLeast(1), "intermediate ranges kept per drone pair and keyframe"));
  t->push_back(Scalar(k + "max_detections_per_pair",
                      SF_MEMBER(estimator.factors.max_detections_per_pair), AtLeast(1),
                      "intermediate detections kept per drone pair and keyframe"));
  t->push_back(Scalar(k + "max_measurement_age_s",
                      SF_MEMBER(estimator.factors.max_measurement_age_s), AtLeast(0),
                      "older intermediate measurements are dropped"));
}

void AddPruningOptions(std::vector<Option>* t) {
  const std::string p = "estimator.pruning.";
  t->push_back(Scalar(p + "enabled", SF_MEMBER(estimator.pruning.enabled), Any(),
                      "the paper's hover pruning: a hovering drone's poses merge into one "
                      "variable"));
  t->push_back(Scalar(p + "max_displacement_m", SF_MEMBER(estimator.pruning.max_displacement_m),
                      AtLeast(0), "a drone hovers while its VIO moved less than this..."));
  t->push_back(Scalar(p + "max_yaw_change_rad", SF_MEMBER(estimator.pruning.max_yaw_change_rad),
                      AtLeast(0), "...and turned less than this"));
  t->push_back(Scalar(p + "max_span_s", SF_MEMBER(estimator.pruning.max_span_s), Any(),
                      "a merged variable spans at most this long (VIO yaw drift); ≤ 0: no limit"));
  t->push_back(Scalar(p + "max_self_motion_m", SF_MEMBER(estimator.pruning.max_self_motion_m),
                      Any(),
                      "...and ends once drone k has moved this far (k's VIO drift); ≤ 0: no "
                      "limit"));
  t->push_back(Named(p + "range_policy", SF_MEMBER(estimator.pruning.range_policy),
                     ParseRangePolicy, RangePolicyName, "drop | merge",
                     "a range between two hovering drones is dropped (paper), or joins their "
                     "measurement stack as one more row"));
}

void AddInitOptions(std::vector<Option>* t) {
  const std::string i = "estimator.init.";
  t->push_back(Scalar(i + "min_motion_m", SF_MEMBER(estimator.init.min_motion_m), AtLeast(0),
                      "path of k and i within the window, for a range-only initialization"));
  t->push_back(Scalar(i + "min_ranges", SF_MEMBER(estimator.init.min_ranges), AtLeast(0),
                      "ranges needed for a range-only initialization"));
  t->push_back(Scalar(i + "min_detections", SF_MEMBER(estimator.init.min_detections), AtLeast(0),
                      "detections needed for a detection initialization"));
  t->push_back(Scalar(i + "yaw_hypotheses", SF_MEMBER(estimator.init.yaw_hypotheses), AtLeast(1),
                      "random-start yaws, evenly over (−180°, 180°]"));
  t->push_back(Scalar(i + "translation_trials", SF_MEMBER(estimator.init.translation_trials),
                      AtLeast(1), "random-start translations per yaw; the lowest cost wins"));
  t->push_back(Scalar(i + "small_yaw_assumption", SF_MEMBER(estimator.init.small_yaw_assumption),
                      Any(), "only try yaw near 0 (the original paper)"));
  t->push_back(Scalar(i + "max_normalized_cost", SF_MEMBER(estimator.init.max_normalized_cost),
                      Above(0), "accept the best trial when 2·cost/residuals is below this"));
  t->push_back(Scalar(i + "ambiguity_ratio", SF_MEMBER(estimator.init.ambiguity_ratio), AtLeast(1),
                      "a distinct trial this close in cost means \"wait\""));
  t->push_back(Scalar(i + "distinct_position_m", SF_MEMBER(estimator.init.distinct_position_m),
                      AtLeast(0),
                      "two trials are distinct when they put the drone this far apart at any "
                      "of its keyframes in the window..."));
  t->push_back(Scalar(i + "distinct_yaw_rad", SF_MEMBER(estimator.init.distinct_yaw_rad),
                      AtLeast(0), "...or their yaws differ by this much,"));
  t->push_back(Scalar(i + "yaw_free_below_m", SF_MEMBER(estimator.init.yaw_free_below_m),
                      AtLeast(0),
                      "...but the yaw only counts when the drone's VIO positions in the window "
                      "span at least this: a drone that barely moves has a yaw ranges cannot "
                      "see"));
  t->push_back(Scalar(i + "retry_interval_s", SF_MEMBER(estimator.init.retry_interval_s),
                      AtLeast(0), "a rejected initialization is retried after this long"));
  t->push_back(
      Scalar(i + "seed", SF_MEMBER(estimator.init.seed), Any(), "seed of the random starts"));
  t->push_back(HeightOffsets(
      "o_d with world height = VIO z + o_d (an oracle input when taken from ground truth); "
      "when both k and i have one, the initialization holds the alignment's z at o_i − o_k "
      "(σ height_sigma_m). Resolves the z mirror of drones moving in horizontal planes"));
  t->push_back(Scalar(i + "height_sigma_m", SF_MEMBER(estimator.init.height_sigma_m), Above(0),
                      "σ of the height_offsets constraint"));
  t->push_back(Scalar(i + "mirror_check_interval_s",
                      SF_MEMBER(estimator.init.mirror_check_interval_s), Any(),
                      "how often a placed drone's z mirror is tested until resolved; its "
                      "estimates are flagged z_ambiguous until then (< 0: never, no flags)"));
  t->push_back(Scalar(i + "mirror_min_cost_gap", SF_MEMBER(estimator.init.mirror_min_cost_gap),
                      Above(0),
                      "resolved once its mirror image (it and the drones not yet resolved "
                      "reflected through k's mean height, refitted on that side) costs this "
                      "much more than its alignment (10.83/2: χ²₁ at 99.9%)"));
  t->push_back(Scalar(i + "mirror_min_separation_m",
                      SF_MEMBER(estimator.init.mirror_min_separation_m), AtLeast(0),
                      "not flagged while the drone's height stays this close to k's at every "
                      "keyframe: its mirror image is itself (ground robots at z = 0)"));
  t->push_back(Scalar(i + "mirror_flip", SF_MEMBER(estimator.init.mirror_flip), Any(),
                      "re-install a drone (and the drones reflected with it) at its mirror "
                      "image when that fits better by mirror_min_cost_gap (health event "
                      "z_mirror_flip)"));
}

// Anonymous sightings in the initialization (estimator/alignment_initializer.h).
void AddSightingOptions(std::vector<Option>* t) {
  const std::string i = "estimator.init.";
  t->push_back(Scalar(i + "use_sightings", SF_MEMBER(estimator.init.use_sightings), Any(),
                      "anonymous detections no placed drone explains join the initialization's "
                      "trials when they can only be of the drone being placed"));
  t->push_back(Scalar(i + "sighting_range_gate_m", SF_MEMBER(estimator.init.sighting_range_gate_m),
                      AtLeast(0),
                      "with several drones unplaced, a sighting by k is labelled drone i when its "
                      "distance is within this of k's UWB range to i..."));
  t->push_back(Scalar(i + "sighting_range_margin_m",
                      SF_MEMBER(estimator.init.sighting_range_margin_m), AtLeast(0),
                      "...and this much nearer to it than to k's range to every other unplaced "
                      "drone"));
  t->push_back(Scalar(i + "sighting_range_age_s", SF_MEMBER(estimator.init.sighting_range_age_s),
                      AtLeast(0), "the ranges that label a sighting are at most this far from it"));
  t->push_back(Scalar(i + "min_sighting_inlier_share",
                      SF_MEMBER(estimator.init.min_sighting_inlier_share), Closed(0, 1),
                      "the winning alignment must explain this share of the sightings it used "
                      "(χ² 99%)"));
  t->push_back(Scalar(i + "max_sightings", SF_MEMBER(estimator.init.max_sightings), AtLeast(0),
                      "at most this many sightings per attempt, spread over the window"));
  t->push_back(Scalar(i + "min_sightings", SF_MEMBER(estimator.init.min_sightings), AtLeast(1),
                      "this many usable sightings start an attempt before the ranges alone would"));
  t->push_back(
      Scalar(i + "joint_pairs", SF_MEMBER(estimator.init.joint_pairs), Any(),
             "with exactly two drones unplaced, fit both alignments at once, each "
             "sighting of whichever drone explains it best (estimator/joint_initializer.h)"));
  t->push_back(Scalar(i + "joint_candidates", SF_MEMBER(estimator.init.joint_candidates),
                      AtLeast(1),
                      "the joint fits start from this many distinct single-drone trials of each "
                      "drone, paired"));
  t->push_back(Scalar(i + "joint_translation_trials",
                      SF_MEMBER(estimator.init.joint_translation_trials), AtLeast(1),
                      "random translation starts per yaw hypothesis of those single-drone trials"));
}

// The fault detectors of issue 16 (estimator/health_monitor.h, vio_jump.h).
void AddFaultDetectorOptions(const std::string& h, std::vector<Option>* t) {
  t->push_back(Scalar(h + "jump_false_alarm", SF_MEMBER(estimator.health.jump_false_alarm),
                      HalfOpen(0, 1),
                      "VIO jump innovation test: the false-alarm probability of the χ²(3) test "
                      "of the position shift that a drone's ranges and detections after a step "
                      "in its VIO call for; a confirmed jump is undone and the drone re-aligned "
                      "after it; 0: off"));
  t->push_back(Scalar(h + "jump_prediction_sigma_m",
                      SF_MEMBER(estimator.health.jump_prediction_sigma_m), AtLeast(0),
                      "σ of the predicted position, added to the shift's covariance in the "
                      "innovation test (m)"));
  t->push_back(Scalar(h + "jump_min_step_m", SF_MEMBER(estimator.health.jump_min_step_m), Above(0),
                      "a VIO step is a jump candidate when its position is this far from the "
                      "previous sample's velocity prediction (m)"));
  t->push_back(Scalar(h + "jump_min_step_yaw_rad",
                      SF_MEMBER(estimator.health.jump_min_step_yaw_rad), Above(0),
                      "... or when its yaw turns this much in one step (rad)"));
  t->push_back(Scalar(h + "silent_after_s", SF_MEMBER(estimator.health.silent_after_s), AtLeast(0),
                      "report a drone silent (health event) after this long without its VIO, "
                      "and again when it comes back (s); 0: off"));
  t->push_back(Scalar(h + "clock_window_s", SF_MEMBER(estimator.health.clock_window_s), AtLeast(0),
                      "clock check: the least delay (arrival − stamp) of each drone's messages "
                      "over windows this long (s); 0: off"));
  t->push_back(Scalar(h + "clock_ahead_s", SF_MEMBER(estimator.health.clock_ahead_s), AtLeast(0),
                      "warn (once) of a drone whose messages arrive more than this before their "
                      "stamps: its clock runs ahead of this drone's (s); 0: off"));
  t->push_back(Scalar(h + "clock_offset_warn_s", SF_MEMBER(estimator.health.clock_offset_warn_s),
                      AtLeast(0),
                      "warn (once) of a drone whose least delay differs from the median of the "
                      "other drones' by more than this: an inconsistent clock offset (s); 0: off"));
}

void AddHealthOptions(std::vector<Option>* t) {
  const std::string h = "estimator.health.";
  t->push_back(Scalar(h + "reinit_normalized_cost",
                      SF_MEMBER(estimator.health.reinit_normalized_cost), Above(0),
                      "re-initialize a drone after reinit_solves consecutive solves whose "
                      "normalized cost of its ranges and detections exceeds this"));
  t->push_back(Scalar(h + "reinit_solves", SF_MEMBER(estimator.health.reinit_solves), AtLeast(1),
                      "see reinit_normalized_cost"));
  t->push_back(Scalar(h + "lost_gated_fraction", SF_MEMBER(estimator.health.lost_gated_fraction),
                      Any(),
                      "when at least this fraction (and lost_min_gated) of a drone's window "
                      "ranges and detections were refused by the gates, its estimate has "
                      "drifted from what it measures: the refused ones are added ungated "
                      "(robust losses still apply); ≤ 0: off. On MRCLAM (900 s of wheel "
                      "odometry) the gates had locked drifting estimates out of their "
                      "corrections: 2.64 → 0.95 m (0.93 m with the gates off altogether)"));
  t->push_back(Scalar(h + "lost_min_gated", SF_MEMBER(estimator.health.lost_min_gated), AtLeast(0),
                      "see lost_gated_fraction"));
  AddFaultDetectorOptions(h, t);
}

void AddSolverOptions(std::vector<Option>* t) {
  const std::string s = "estimator.solver.";
  t->push_back(Named(s + "trust_region", SF_MEMBER(estimator.solver.trust_region), ParseTrustRegion,
                     TrustRegionName, "levenberg_marquardt (lm) | dogleg",
                     "Ceres trust-region strategy"));
  t->push_back(Named(s + "sparse_library", SF_MEMBER(estimator.solver.sparse_library),
                     ParseSparseLibrary, SparseLibraryName,
                     "suite_sparse | eigen_sparse | cx_sparse",
                     "sparse Cholesky of the normal equations (SPARSE_NORMAL_CHOLESKY)"));
  t->push_back(Scalar(s + "num_threads", SF_MEMBER(estimator.solver.num_threads), AtLeast(1),
                      "Ceres threads per solve"));
  t->push_back(Scalar(s + "max_iterations", SF_MEMBER(estimator.solver.max_iterations), AtLeast(1),
                      "iterations per solve"));
  t->push_back(Scalar(s + "max_time_s", SF_MEMBER(estimator.solver.max_time_s), AtLeast(0),
                      "wall-clock limit per solve; 0: none (replay); nodes use 0.2 when 0"));
  t->push_back(Scalar(s + "function_tolerance", SF_MEMBER(estimator.solver.function_tolerance),
                      AtLeast(0), "Ceres function tolerance"));
  t->push_back(Scalar(s + "gradient_tolerance", SF_MEMBER(estimator.solver.gradient_tolerance),
                      AtLeast(0), "Ceres gradient tolerance"));
  t->push_back(Scalar(s + "parameter_tolerance", SF_MEMBER(estimator.solver.parameter_tolerance),
                      AtLeast(0), "Ceres parameter tolerance"));
  t->push_back(Scalar(s + "early_stop_decrease", SF_MEMBER(estimator.solver.early_stop_decrease),
                      AtLeast(0),
                      "a step lowering the cost by less than this fraction ends the solve "
                      "(the step is kept; 0: off)"));
  t->push_back(Scalar(s + "jacobi_scaling", SF_MEMBER(estimator.solver.jacobi_scaling), Any(),
                      "Ceres' Jacobi scaling of the Jacobian columns"));
  t->push_back(Scalar(s + "reuse_problem", SF_MEMBER(estimator.solver.reuse_problem), Any(),
                      "keep the Ceres problem between solves (false: rebuilt each solve)"));
  const std::string m = "estimator.marginalization.";
  t->push_back(Named(
      m + "strategy", SF_MEMBER(estimator.marginalization.strategy),
      marginalization::ParseMarginalizationStrategy,
      [](marginalization::MarginalizationStrategy v) { return marginalization::ToString(v); },
      "drop | schur | schur_fej",
      "what leaves the window: dropped, or a Schur-complement prior (with "
      "first-estimate Jacobians); docs/marginalization.md"));
  t->push_back(Scalar(m + "eigenvalue_threshold",
                      SF_MEMBER(estimator.marginalization.eigenvalue_threshold), HalfOpen(0, 1),
                      "eigenvalues below this fraction of the largest count as zero"));
  t->push_back(Scalar("estimator.output_covariance", SF_MEMBER(estimator.output_covariance), Any(),
                      "each solve output carries the marginal covariance of the relative pose "
                      "(one more factorization per solve); `eval` reports NEES from it"));
  t->push_back(Scalar("estimator.compute_slowdown", SF_MEMBER(estimator.compute_slowdown),
                      AtLeast(0),
                      "0: the real-time prediction uses each solve at once (deterministic); F > 0: "
                      "only F × its measured time after it started, as on a board F times slower "
                      "(the stream then depends on the machine's load)"));
}

void AddFactorOptions(std::vector<Option>* t) {
  const std::string e = "estimator.";
  t->push_back(Named(e + "jacobians", SF_MEMBER(estimator.factors.jacobians), ParseJacobianMode,
                     JacobianModeName, "analytic | autodiff", "residual Jacobians"));
  t->push_back(Scalar(e + "stack_measurements", SF_MEMBER(estimator.factors.stack_measurements),
                      Any(),
                      "one Ceres block per variable pair, holding all its ranges and detections "
                      "(false: one per measurement, as the original system)"));
  t->push_back(
      Scalar(e + "use_uwb", SF_MEMBER(estimator.factors.use_uwb), Any(), "UWB range residuals"));
  t->push_back(Scalar(e + "init_uses_uwb", SF_MEMBER(estimator.init.uses_uwb), Any(),
                      "ranges serve the initialization even when use_uwb is off (the paper's "
                      "\"Without UWB\")"));
  t->push_back(Scalar(e + "use_detections", SF_MEMBER(estimator.factors.use_detections), Any(),
                      "visual detection residuals"));
  t->push_back(Scalar(e + "uwb_sigma_m", SF_MEMBER(estimator.factors.uwb_sigma_m), Above(0),
                      "σ of a range that carries none (the log's noise figure overrides)"));
  t->push_back(Scalar(e + "uwb_gate_m", SF_MEMBER(estimator.factors.uwb_gate_m), Any(),
                      "|predicted − measured| gate after initialization; ≤ 0: off"));
  t->push_back(Scalar(e + "detection_gate_chi2", SF_MEMBER(estimator.factors.detection_gate_chi2),
                      Any(), "Mahalanobis² gate of detections; ≤ 0: off"));
  t->push_back(Scalar(e + "detection_gate_prediction_sigma_m",
                      SF_MEMBER(estimator.factors.detection_gate_prediction_sigma_m), AtLeast(0),
                      "σ of the prediction, added to the detection gate's covariance"));
  t->push_back(Scalar(e + "anonymous_match_gate_m", SF_MEMBER(estimator.association.match_gate_m),
                      Above(0), "largest disparity of an anonymous detection matched to a drone"));
  t->push_back(Scalar(e + "broadcast_labels", SF_MEMBER(estimator.association.broadcast_labels),
                      Any(),
                      "each observer broadcasts its anonymous detections with the label its ID "
                      "matching gave, when it gave it; the others use that label and do not match "
                      "them again (replay in lockstep, one thread)"));
  AddLoss(t, e + "uwb_loss", SF_MEMBER(estimator.factors.uwb_loss), "ranges");
  t->push_back(Scalar(e + "uwb_loss_long_only", SF_MEMBER(estimator.factors.uwb_loss_long_only),
                      Any(),
                      "the range loss only where a range is longer than predicted (a blocked "
                      "path lengthens a UWB range, never shortens it); needs stack_measurements"));
  AddLoss(t, e + "detection_loss", SF_MEMBER(estimator.factors.detection_loss), "detections");
  const std::string h = e + "height_";
  t->push_back(Scalar(e + "use_height", SF_MEMBER(estimator.factors.height.use), Any(),
                      "height factors from a log's height.csv; they resolve the z mirror too"));
  t->push_back(Scalar(h + "sigma_m", SF_MEMBER(estimator.factors.height.sigma_m), Above(0),
                      "σ of a height sample that carries none"));
  AddLoss(t, h + "loss", SF_MEMBER(estimator.factors.height.loss), "heights");
  t->push_back(Scalar(h + "max_gap_s", SF_MEMBER(estimator.factors.height.max_gap_s), AtLeast(0),
                      "largest gap between a keyframe and its height sample"));
  t->push_back(Scalar(h + "min_floor_samples",
                      SF_MEMBER(estimator.factors.height.min_floor_samples), AtLeast(1),
                      "own height samples before the floor is known"));
  t->push_back(Scalar(h + "floor_window_s", SF_MEMBER(estimator.factors.height.floor_window_s),
                      Above(0), "the floor: median of VIO z − height over this window"));
  const std::string v = "estimator.vio_noise.";
  t->push_back(Scalar(v + "c_p", SF_MEMBER(estimator.factors.vio_noise.c_p), AtLeast(0),
                      "VIO position variance per metre travelled, m²/m"));
  t->push_back(Scalar(v + "c_psi", SF_MEMBER(estimator.factors.vio_noise.c_psi), AtLeast(0),
                      "VIO yaw variance per metre travelled, rad²/m"));
  t->push_back(Scalar(v + "min_pos_sigma_m", SF_MEMBER(estimator.factors.vio_noise.min_pos_sigma_m),
                      Above(0), "floor on the VIO position σ"));
  t->push_back(Scalar(v + "min_yaw_sigma_rad",
                      SF_MEMBER(estimator.factors.vio_noise.min_yaw_sigma_rad), Above(0),
                      "floor on the VIO yaw σ"));
}

#undef SF_MEMBER

// The keys directly under `prefix` ("" for the top level), in table order.
std::vector<std::string> KeysUnder(const std::string& prefix) {
  std::vector<std::string> keys;
  for (const Option& o : RunConfigOptions()) {
    if (!prefix.empty() && o.path.compare(0, prefix.size() + 1, prefix + ".") != 0) continue;
    const std::string rest = prefix.empty() ? o.path : o.path.substr(prefix.size() + 1);
    const std::string key = rest.substr(0, rest.find('.'));
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
  }
  return keys;
}

const Option* Find(const std::string& path) {
  for (const Option& o : RunConfigOptions()) {
    if (o.path == path) return &o;
  }
  return nullptr;
}

void ReadSection(const io::YamlField& f, const std::string& prefix, RunConfig* c) {
  const std::vector<std::string> keys = KeysUnder(prefix);
  if (!prefix.empty()) f.ExpectMap(keys);
  for (const std::string& key : keys) {
    if (!f.Has(key)) continue;
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (const Option* o = Find(path)) {
      o->read(f[key], c);
    } else {
      ReadSection(f[key], path, c);
    }
  }
}

}  // namespace

const std::vector<Option>& RunConfigOptions() {
  static const std::vector<Option> table = [] {
    std::vector<Option> t;
    AddRunOptions(&t);
    AddFrameOptions(&t);
    AddFactorOptions(&t);
    AddKeyframeOptions(&t);
    AddPruningOptions(&t);
    AddInitOptions(&t);
    AddSightingOptions(&t);
    AddHealthOptions(&t);
    AddSolverOptions(&t);
    return t;
  }();
  return table;
}

void ReadOptions(const io::YamlField& root, RunConfig* c) { ReadSection(root, "", c); }

std::vector<std::string> OptionTopLevelKeys() { return KeysUnder(""); }

void ValidateOptions(const RunConfig& c) {
  for (const Option& o : RunConfigOptions()) {
    const std::string why = o.check(c);
    if (!why.empty()) {
      throw ConfigError(fmt::format("option '{}': {}, got {}", o.path, why, o.value(c)));
    }
  }
}

}  // namespace swarmfuse::apps
