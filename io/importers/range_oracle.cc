#include "io/importers/range_oracle.h"

#include <fmt/format.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "io/importers/truth_check.h"

namespace swarmfuse::importers {

std::string DescribeRangeOracle(const RangeOracleOptions& o) {
  switch (o.mode) {
    case RangeOracleMode::kExact:
      return "exact";
    case RangeOracleMode::kGauss:
      return fmt::format("gauss {:g}", o.value);
    case RangeOracleMode::kInliers:
      return fmt::format("inliers {:g}", o.value);
  }
  return "?";
}

RangeOracleCounts RewriteRangesFromTruth(SwarmLog& log, const RangeOracleOptions& o) {
  if (log.groundtruth.empty()) {
    throw std::invalid_argument("the log has no groundtruth.csv: no true distance to rewrite from");
  }
  if (o.mode != RangeOracleMode::kExact && !(std::isfinite(o.value) && o.value > 0)) {
    throw std::invalid_argument(fmt::format("value: the {} mode needs a value > 0 (m), got {}",
                                            o.mode == RangeOracleMode::kGauss ? "gauss" : "inliers",
                                            o.value));
  }
  const TruthTrack truth(log.groundtruth, o.max_truth_gap_s);
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  RangeOracleCounts c;
  std::vector<UwbRange> kept;
  kept.reserve(log.uwb.size());
  for (UwbRange u : log.uwb) {
    ++c.read;
    const std::optional<double> error = UwbRangeError(log, truth, u);
    if (!error) {
      ++c.no_truth;
      kept.push_back(u);
      continue;
    }
    const double distance = u.range_m - *error;
    if (o.mode == RangeOracleMode::kInliers) {
      if (std::abs(*error) > o.value) {
        ++c.dropped;
        continue;
      }
    } else if (o.mode == RangeOracleMode::kExact) {
      u.range_m = distance;
      u.std_m = o.exact_std_m;
      ++c.rewritten;
    } else {
      // A range is never negative (the log format refuses it).
      u.range_m = std::max(0.0, distance + o.value * noise(rng));
      u.std_m = o.value;
      ++c.rewritten;
    }
    kept.push_back(u);
  }
  log.uwb = std::move(kept);
  return c;
}

}  // namespace swarmfuse::importers
