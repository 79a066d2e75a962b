// A log's UWB ranges rewritten from its ground truth: a diagnostic of how much
// of an estimator's error its ranges cause (docs/datasets.md, "What limits
// MiLUV"). Every mode uses the truth, so no figure from a rewritten log is a
// result; `swarmfuse oracle-ranges` marks the log's provenance so.
#ifndef SWARMFUSE_IO_IMPORTERS_RANGE_ORACLE_H_
#define SWARMFUSE_IO_IMPORTERS_RANGE_ORACLE_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/swarm_log.h"

namespace swarmfuse::importers {

enum class RangeOracleMode {
  kExact,    // each range is the true antenna-to-antenna distance
  kGauss,    // the true distance plus N(0, value²)
  kInliers,  // the log's own ranges, without those more than `value` m off
};

struct RangeOracleOptions {
  RangeOracleMode mode = RangeOracleMode::kExact;
  double value = 0.0;         // kGauss: σ [m]; kInliers: the largest |error| kept [m]
  double exact_std_m = 0.02;  // the std_m an exact range gets
  uint32_t seed = 7;          // of the kGauss noise
  // Truth is interpolated across gaps up to this long (MURP's is at 1 Hz).
  double max_truth_gap_s = 1.5;
};

struct RangeOracleCounts {
  size_t read = 0, rewritten = 0, dropped = 0;
  size_t no_truth = 0;  // kept as they are: a drone had no truth at their time
};

// Rewrites log.uwb in place. Throws std::invalid_argument naming the option
// when the log has no ground truth or `value` does not suit the mode.
RangeOracleCounts RewriteRangesFromTruth(SwarmLog& log, const RangeOracleOptions& options);

// "exact", "gauss", "inliers"; and back, case-insensitively (nullopt if none).
std::string RangeOracleModeName(RangeOracleMode mode);
std::optional<RangeOracleMode> RangeOracleModeFromName(std::string_view name);
// "exact, gauss, inliers".
std::string RangeOracleModeNames();

// "exact", "gauss 0.1", "inliers 0.25".
std::string DescribeRangeOracle(const RangeOracleOptions& options);

}  // namespace swarmfuse::importers

#endif  // SWARMFUSE_IO_IMPORTERS_RANGE_ORACLE_H_
