// meta.yaml of a log: drones, antennas, calibration, camera, noise figures,
// provenance and the frame of detections.csv (docs/log-format.md).
#ifndef SWARMFUSE_IO_META_YAML_H_
#define SWARMFUSE_IO_META_YAML_H_

#include <optional>
#include <string>

#include "core/swarm_log.h"
#include "io/log_error.h"

namespace swarmfuse::io {

// YAML text of `meta`, deterministic, numbers in shortest round-trip form.
std::string FormatMetaYaml(const LogMeta& meta);

// What ParseMetaYaml saw beyond the values it returns.
struct MetaYamlInfo {
  // Whether the file names detection_frame (a log with detections must: the
  // reader refuses to guess the frame).
  bool has_detection_frame = false;
};

// Parses meta.yaml text. Problems go to `sink` as file "meta.yaml" with the
// YAML line and the key path as column (e.g. "camera.fx"). Returns nullopt
// when the file is unusable (bad YAML, missing drones); smaller problems are
// reported and the rest of the meta is still returned.
std::optional<LogMeta> ParseMetaYaml(const std::string& text, IssueSink& sink,
                                     MetaYamlInfo* info = nullptr);

}  // namespace swarmfuse::io

#endif  // SWARMFUSE_IO_META_YAML_H_
