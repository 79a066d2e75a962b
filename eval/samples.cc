#include "eval/samples.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "io/atomic_file.h"

namespace swarmfuse::eval {
namespace {

using PairKey = std::pair<DroneId, DroneId>;

// First (re)initialization time of each pair, as Evaluate reads it.
std::map<PairKey, Time> FirstInit(const ReplayResult& result) {
  std::map<PairKey, Time> init_at;
  for (const auto& e : result.init_events) init_at.try_emplace({e.observer, e.target}, e.t);
  return init_at;
}

// Estimates before the pair's initialization + settle are not scored; a pair
// without an init event (a baseline that does not report one) is scored
// from its first estimate.
std::vector<ScoredSample> Select(const ReplayResult& result, const EvalOptions& options,
                                 const GroundTruth* gt) {
  const auto init_at = FirstInit(result);
  std::vector<ScoredSample> out;
  for (const auto& e : result.estimates) {
    auto it = init_at.find({e.observer, e.target});
    if (it != init_at.end() && e.t < it->second + options.settle_s) continue;
    ScoredSample s{e.observer, e.target, e.kind, e.t, e.pose, std::nullopt, e.covariance};
    if (gt) {
      s.truth = gt->Relative(e.observer, e.target, e.t);
      if (!s.truth) continue;
    }
    out.push_back(s);
  }
  // Sorted through indices: moving std::optional<Pose4> inside std::sort
  // trips a GCC 12 -Wmaybe-uninitialized false positive.
  std::vector<size_t> order(out.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&out](size_t i, size_t j) {
    const ScoredSample &a = out[i], &b = out[j];
    return std::tie(a.observer, a.target, a.kind, a.t) <
           std::tie(b.observer, b.target, b.kind, b.t);
  });
  std::vector<ScoredSample> sorted;
  sorted.reserve(out.size());
  for (size_t i : order) sorted.push_back(out[i]);
  return sorted;
}

}  // namespace

std::string_view StreamName(RelativeEstimate::Kind kind) {
  return kind == RelativeEstimate::Kind::kSolve ? "solve" : "realtime";
}

std::vector<ScoredSample> ScoredSamples(const SwarmLog& log, const ReplayResult& result,
                                        const EvalOptions& options) {
  if (log.groundtruth.empty()) {
    throw std::invalid_argument("the log has no groundtruth.csv: nothing to evaluate against");
  }
  const GroundTruth gt(log, options.max_gt_gap_s);
  std::vector<ScoredSample> samples = Select(result, options, &gt);
  // Evaluate's pairs: those of the log's drones (an anchor is estimated, not scored).
  const std::set<DroneId> drones(log.meta.drones.begin(), log.meta.drones.end());
  samples.erase(std::remove_if(samples.begin(), samples.end(),
                               [&](const ScoredSample& s) {
                                 return !drones.count(s.observer) || !drones.count(s.target);
                               }),
                samples.end());
  return samples;
}

std::vector<ScoredSample> UnscoredSamples(const ReplayResult& result, const EvalOptions& options) {
  return Select(result, options, nullptr);
}

Vector4 SampleError(const ScoredSample& s) {
  if (!s.truth) throw std::logic_error("SampleError: a sample without truth");
  return s.estimate.Boxminus(*s.truth);
}

void WriteErrorsCsv(const std::vector<ScoredSample>& samples, const std::filesystem::path& path) {
  io::AtomicFile file(path);
  auto& out = file.out();
  out.print("t,observer,target,stream,err_x_m,err_y_m,err_z_m,err_yaw_deg,err_pos_m\n");
  for (const ScoredSample& s : samples) {
    const Vector4 e = SampleError(s);
    out.print("{},{},{},{},{},{},{},{},{}\n", s.t, s.observer, s.target, StreamName(s.kind), e[0],
              e[1], e[2], e[3] * 180.0 / M_PI, e.head<3>().norm());
  }
  file.Commit();
}

}  // namespace swarmfuse::eval
