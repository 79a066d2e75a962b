// The error distributions `swarmfuse eval` reports next to the RMSEs, as evo
// reports them: the absolute pose error (APE) of every scored sample, and the
// relative pose error (RPE) over a stated distance travelled.
//
// APE of a sample: ‖p̂ − p‖ (m) and |wrap(ψ̂ − ψ)| (deg), in the observer's
// yaw-aligned frame (evo_ape's trans_part and angle_deg on the export).
//
// RPE over δ metres, per pair and stream, following evo_rpe with
// `--delta δ --delta_unit m --pairs_from_reference` (consecutive pairs):
// walking the truth ^{b_k}P_i in time order, a sample is marked when the
// truth's path since the previous mark reaches δ (the first mark after δ from
// the first sample). For each two successive marks a, b:
//   Q = Between(truth_a, truth_b),  P = Between(est_a, est_b),
//   E = Between(Q, P);  errors ‖E.p‖ (m) and |E.ψ| (deg).
// Note that this path is the path of the *relative* pose: it grows when
// either drone moves or the observer turns.
#ifndef SWARMFUSE_EVAL_ERROR_DETAIL_H_
#define SWARMFUSE_EVAL_ERROR_DETAIL_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/samples.h"

namespace swarmfuse::eval {

// Of a set of non-negative errors. std is the population σ (numpy's np.std,
// as evo); median interpolates between the two middle values. All 0 when n = 0.
struct Distribution {
  size_t n = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
};
Distribution Summarize(const std::vector<double>& errors);

struct RpeErrors {
  std::vector<double> pos_m, yaw_deg;  // one per consecutive pair of marks
};
// `samples`: one pair and stream, time-sorted, each with truth.
RpeErrors RelativePoseErrors(const std::vector<ScoredSample>& samples, double delta_m);

struct StreamDetail {
  Distribution ape_pos_m, ape_yaw_deg;
  Distribution rpe_pos_m, rpe_yaw_deg;  // n: number of RPE pairs
};

struct PairDetail {
  DroneId observer = 0, target = 0;
  StreamDetail realtime, solve;
};

struct EvalDetail {
  double rpe_delta_m = 1.0;
  std::vector<PairDetail> pairs;  // every ordered pair of `drones`
  StreamDetail realtime, solve;   // pooled: every sample (and RPE pair) weighs the same
};

// `samples` as ScoredSamples returns them.
EvalDetail EvaluateDetail(const std::vector<ScoredSample>& samples,
                          const std::vector<DroneId>& drones, double rpe_delta_m);

// Adds the fields of docs/eval.md ("Distributions and RPE") to ToJson's
// output: ape_pos_m, ape_yaw_deg, rpe_pos_m, rpe_yaw_deg ({n, rmse, mean,
// median, std, min, max}) in overall, overall_solve, pairs[] and
// pairs[].solve, and rpe_delta_m at the top. Existing fields are untouched.
void AddDetailToJson(const EvalDetail& detail, nlohmann::json& metrics);

// A table of the pooled and per-pair distributions of the real-time stream.
std::string FormatDetail(const EvalDetail& detail);

}  // namespace swarmfuse::eval

#endif  // SWARMFUSE_EVAL_ERROR_DETAIL_H_
