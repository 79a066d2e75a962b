// Accuracy of relative estimates against ground truth, as in Tables I and II
// of the paper: RMSE of ^{b_k}x, y, z (m) and yaw (deg) of every drone i in
// the yaw-aligned body frame of every observer k.
#ifndef SWARMFUSE_EVAL_METRICS_H_
#define SWARMFUSE_EVAL_METRICS_H_

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/swarm_log.h"
#include "eval/replay.h"

namespace swarmfuse::eval {

struct ErrorStats {
  size_t n = 0;
  double rmse_x_m = 0, rmse_y_m = 0, rmse_z_m = 0, rmse_yaw_deg = 0, rmse_pos_m = 0;
  // Mean absolute errors: mean ‖position error‖ and mean |yaw error|, as
  // MURP (Fishberg et al. 2024) reports them.
  double mae_pos_m = 0, mae_yaw_deg = 0;
  // Horizontal errors alone, ‖(e_x, e_y)‖: what is left to score where the
  // data leaves the z mirror unresolved.
  double rmse_xy_m = 0, mae_xy_m = 0;
  // The share of samples the estimator flagged z-ambiguous.
  double z_ambiguous_share = 0;
};

// Accumulates squared errors; Finish() turns sums into RMSEs.
class ErrorAccumulator {
 public:
  void Add(const Pose4& estimate, const Pose4& truth, bool z_ambiguous = false);
  void Merge(const ErrorAccumulator& other);
  ErrorStats Finish() const;

 private:
  size_t n_ = 0;
  double sx_ = 0, sy_ = 0, sz_ = 0, syaw_ = 0;
  double abs_pos_ = 0, abs_yaw_ = 0, abs_xy_ = 0;
  size_t n_z_ambiguous_ = 0;
};

// Consistency of the estimates that carry a covariance (solve outputs with
// estimator.output_covariance): NEES = eᵀΣ⁻¹e, e = estimate ⊟ truth, 4 dof.
struct NeesStats {
  size_t n = 0;
  double mean = 0;       // ≈ 4 when consistent; above: overconfident; below: too cautious
  double inside_95 = 0;  // share of samples with NEES ≤ NeesBound95()
};

// χ²₄(0.95) ≈ 9.49 (Boost.Math): a consistent estimate's NEES stays below it
// 95% of the time.
double NeesBound95();

class NeesAccumulator {
 public:
  // Skipped (false) when `covariance` is not positive definite.
  bool Add(const Pose4& estimate, const Matrix4& covariance, const Pose4& truth);
  void Merge(const NeesAccumulator& other);
  NeesStats Finish() const;

 private:
  size_t n_ = 0, inside_ = 0;
  double sum_ = 0;
};

struct PairReport {
  DroneId observer = 0, target = 0;
  ErrorStats realtime;      // the 100 Hz stream: predictions between solves
  ErrorStats solve;         // solve outputs alone
  double init_time_s = -1;  // since the log start; −1 if never initialized
  // Share of the log's duration, in 0.1 s bins, with a scored real-time
  // estimate; and the longest run of unscored bins after the first scored
  // one, in s (a pair that stops being tracked).
  double scored_fraction = 0;
  double longest_unscored_gap_s = 0;
  NeesStats nees;  // n = 0: no estimate carried a covariance
};

struct EvalOptions {
  // Estimates earlier than this after the pair's initialization are skipped
  // (0 scores everything from the moment of initialization).
  double settle_s = 0.0;
  double max_gt_gap_s = 0.1;  // ground-truth interpolation limit
};

struct EvalReport {
  std::vector<PairReport> pairs;
  ErrorStats realtime, solve;  // pooled over all pairs
  std::map<DroneId, double> traj_length_m;
  double total_traj_length_m = 0;
  double duration_s = 0;
  double solve_ms_median = 0, solve_ms_p95 = 0, solve_ms_max = 0;
  size_t solves = 0;
  double init_time_s = -1;  // latest first-initialization over all pairs
  int uninitialized_pairs = 0;
  double scored_fraction = 0;  // mean over pairs
  NeesStats nees;              // pooled over all pairs
  // Time spans of the estimates and of the ground truth, for the message
  // when nothing could be scored (NaN when empty).
  double estimates_t_begin = 0, estimates_t_end = 0, groundtruth_t_begin = 0, groundtruth_t_end = 0;
  bool nothing_scored() const { return realtime.n == 0 && solve.n == 0; }
};

// An unscored stretch longer than this is flagged in FormatReport.
inline constexpr double kUnscoredGapWarningS = 1.0;

// Throws std::invalid_argument when the log has no ground truth.
EvalReport Evaluate(const SwarmLog& log, const ReplayResult& result,
                    const EvalOptions& options = {});

// Stable field names (docs/eval.md).
nlohmann::json ToJson(const EvalReport& report);
std::string FormatReport(const EvalReport& report);
// Why nothing was scored (the time spans), for report.nothing_scored().
std::string NothingScoredMessage(const EvalReport& report);

// Ground truth ^{b_k}P_i at t, if both drones' truth brackets t.
class GroundTruth {
 public:
  explicit GroundTruth(const SwarmLog& log, double max_gap_s = 0.1);
  std::optional<Pose4> World(DroneId d, Time t) const;
  std::optional<Pose4> Relative(DroneId observer, DroneId target, Time t) const;
  double PathLength(DroneId d) const;

 private:
  std::map<DroneId, std::vector<GroundTruthSample>> by_drone_;
  double max_gap_;
};

}  // namespace swarmfuse::eval

#endif  // SWARMFUSE_EVAL_METRICS_H_
