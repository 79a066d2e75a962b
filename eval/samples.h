// The estimates `swarmfuse eval` scores, one by one, with the truth each was
// scored against: what the error distributions, the RPE, `eval --errors` and
// `swarmfuse export` are built from.
#ifndef SWARMFUSE_EVAL_SAMPLES_H_
#define SWARMFUSE_EVAL_SAMPLES_H_

#include <filesystem>
#include <optional>
#include <string_view>
#include <vector>

#include "core/swarm_log.h"
#include "eval/metrics.h"
#include "eval/replay.h"

namespace swarmfuse::eval {

// One scored estimate ^{b_k}P_i and the truth Between(GT_k(t), GT_i(t)).
struct ScoredSample {
  DroneId observer = 0, target = 0;
  RelativeEstimate::Kind kind = RelativeEstimate::Kind::kPrediction;
  Time t = 0.0;
  Pose4 estimate;
  std::optional<Pose4> truth;         // always set by ScoredSamples
  std::optional<Matrix4> covariance;  // the estimate's, when it has one
};

// "realtime" or "solve", as in the JSON and the CSV files.
std::string_view StreamName(RelativeEstimate::Kind kind);

// The estimates Evaluate scores, by the same rule: from the pair's first
// initialization plus options.settle_s on, where the truth of both drones
// brackets t, of the log's drones (its anchors are not scored). Sorted by
// (observer, target, kind, t), ties in result order.
// Throws std::invalid_argument when the log has no ground truth.
// (Evaluate keeps its own loop for now; eval_detail_test checks that both
// select the same samples.)
std::vector<ScoredSample> ScoredSamples(const SwarmLog& log, const ReplayResult& result,
                                        const EvalOptions& options = {});

// The same selection without ground truth (truth left empty): every estimate
// from the pair's first initialization plus settle_s on. For logs without
// groundtruth.csv, whose estimates can be exported but not scored.
std::vector<ScoredSample> UnscoredSamples(const ReplayResult& result,
                                          const EvalOptions& options = {});

// Error ^{b_k}P_i ⊟ truth: x, y, z in m, yaw in rad (wrapped).
Vector4 SampleError(const ScoredSample& s);

// `eval --errors F`: one line per scored sample,
//   t,observer,target,stream,err_x_m,err_y_m,err_z_m,err_yaw_deg,err_pos_m
// written under a temporary name and renamed when complete.
void WriteErrorsCsv(const std::vector<ScoredSample>& samples, const std::filesystem::path& path);

}  // namespace swarmfuse::eval

#endif  // SWARMFUSE_EVAL_SAMPLES_H_
