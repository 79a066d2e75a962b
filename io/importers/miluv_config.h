// MiLUV's configuration files: config/uwb/tags.yaml (each drone's tags and
// lever arms) and config/uwb/anchors.yaml (the anchor constellations).
// Internal to the MiLUV importer.
#ifndef SWARMFUSE_IO_IMPORTERS_MILUV_CONFIG_H_
#define SWARMFUSE_IO_IMPORTERS_MILUV_CONFIG_H_

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/types.h"

namespace swarmfuse::importers::miluv {

struct Tag {
  DroneId drone;
  int antenna;  // index into the drone's antennas, by increasing tag id
};

struct TagConfig {
  std::map<int, Tag> tags;                               // tag id → drone, antenna
  std::map<DroneId, std::vector<Eigen::Vector3d>> arms;  // per drone, by antenna index
  std::map<DroneId, std::string> names;                  // 1 → "ifo001"
};

// "ifo001" → 1.
std::optional<DroneId> DroneIdFromName(const std::string& name);

// tags.yaml. Throws io::LogError naming the file, line and key.
TagConfig ReadTags(const std::filesystem::path& path);

// Anchor ids of every constellation in anchors.yaml (empty when absent).
std::set<int> ReadAnchorIds(const std::filesystem::path& path);

// The anchors of one constellation in anchors.yaml, by increasing id; empty
// when the file is absent. A constellation the file lacks, or a malformed
// anchor, is an io::LogError naming the file, line and key.
std::map<int, Eigen::Vector3d> ReadConstellation(const std::filesystem::path& path,
                                                 const std::string& name);

}  // namespace swarmfuse::importers::miluv

#endif  // SWARMFUSE_IO_IMPORTERS_MILUV_CONFIG_H_
