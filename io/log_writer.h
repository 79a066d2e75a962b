// Writes a SwarmLog as a log directory (docs/log-format.md).
#ifndef SWARMFUSE_IO_LOG_WRITER_H_
#define SWARMFUSE_IO_LOG_WRITER_H_

#include <filesystem>

#include "core/swarm_log.h"

namespace swarmfuse::io {

// Creates `dir` (and parents) and writes meta.yaml, vio.csv, uwb.csv,
// detections.csv and, when the log has ground truth, groundtruth.csv.
// Rows are stable-sorted by (t, id) and numbers use the shortest text that
// reads back bit-exactly, so the same log always gives the same bytes.
// Detections are written in meta.detection_frame; for kCamera this needs
// meta.camera and the observer's VIO around each detection (else LogError).
// Throws LogError (before writing anything) for non-finite numbers or ids not
// in meta.drones, std::filesystem::filesystem_error on I/O failure. Each file
// is written under a temporary name and renamed; meta.yaml, which every
// reader requires, is removed first and written last, so an interrupted
// write never leaves a directory that reads as a log. It does
// not repeat every reader check (quaternion norms, covariances, ...): run
// ValidateLog on the result when the source is not trusted.
void WriteLog(const SwarmLog& log, const std::filesystem::path& dir);

}  // namespace swarmfuse::io

#endif  // SWARMFUSE_IO_LOG_WRITER_H_
