#include "io/importers/range_oracle.h"

#include <fmt/format.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "core/enum_names.h"
#include "io/importers/truth_check.h"

namespace swarmfuse::importers {

namespace {

constexpr EnumName<RangeOracleMode> kModeNames[] = {{RangeOracleMode::kExact, "exact"},
                                                    {RangeOracleMode::kGauss, "gauss"},
                                                    {RangeOracleMode::kInliers, "inliers"}};

}  // namespace

std::string RangeOracleModeName(RangeOracleMode mode) { return EnumToName(kModeNames, mode); }

std::optional<RangeOracleMode> RangeOracleModeFromName(std::string_view name) {
  return EnumFromName(kModeNames, name);
}

std::string RangeOracleModeNames() { return EnumNameList(kModeNames); }

std::string DescribeRangeOracle(const RangeOracleOptions& o) {
  const std::string name = RangeOracleModeName(o.mode);
  return o.mode == RangeOracleMode::kExact ? name : fmt::format("{} {:g}", name, o.value);
}

RangeOracleCounts RewriteRangesFromTruth(SwarmLog& log, const RangeOracleOptions& o) {
  if (log.groundtruth.empty()) {
    throw std::invalid_argument("the log has no groundtruth.csv: no true distance to rewrite from");
  }
  if (o.mode != RangeOracleMode::kExact && !(std::isfinite(o.value) && o.value > 0)) {
    throw std::invalid_argument(fmt::format("value: the {} mode needs a value > 0 (m), got {}",
                                            RangeOracleModeName(o.mode), o.value));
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
