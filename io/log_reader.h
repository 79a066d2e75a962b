// Reads and validates a log directory (docs/log-format.md).
#ifndef SWARMFUSE_IO_LOG_READER_H_
#define SWARMFUSE_IO_LOG_READER_H_

#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "core/swarm_log.h"
#include "io/log_error.h"
#include "io/log_summary.h"

namespace swarmfuse::io {

struct ReadOptions {
  // A quaternion whose norm is further than this from 1 is an error. Within
  // the tolerance it is normalized (unless already unit to 1e-9, which keeps
  // write→read bit-exact).
  double quaternion_norm_tolerance = 1e-3;
  // Skip groundtruth.csv even when present (e.g. to evaluate blind).
  bool load_groundtruth = true;
  // Receives warnings (unknown columns or keys). Default: dropped.
  std::function<void(const LogIssue&)> on_warning;
};

// Reads the log in `dir`. Throws LogError on the first problem. In memory,
// every stream is stable-sorted by (t, id) and detections are in the
// observer's yaw-aligned body frame whatever the file's frame.
SwarmLog ReadLog(const std::filesystem::path& dir, const ReadOptions& options = {});

struct ValidateOptions {
  ReadOptions read;
  int max_errors_per_file = 20;  // further errors are counted, not listed
};

struct ValidationReport {
  std::vector<LogIssue> errors;
  std::vector<LogIssue> warnings;
  int suppressed_errors = 0;          // beyond max_errors_per_file
  int suppressed_warnings = 0;        // likewise
  std::optional<LogSummary> summary;  // set when there is no error
  bool ok() const { return errors.empty() && suppressed_errors == 0; }
};

// Checks the whole log and reports every problem found (rows with errors
// are skipped and checking goes on), instead of stopping at the first one.
ValidationReport ValidateLog(const std::filesystem::path& dir, const ValidateOptions& options = {});

}  // namespace swarmfuse::io

#endif  // SWARMFUSE_IO_LOG_READER_H_
