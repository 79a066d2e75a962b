// MiLUV (Shalaby et al. 2024, github.com/decargroup/miluv): quadrotors with
// two DW1000 UWB tags each doing two-way ranging, Vicon ground truth, no VIO.
// See docs/datasets.md for every modelling choice.
#ifndef SWARMFUSE_IO_IMPORTERS_MILUV_IMPORTER_H_
#define SWARMFUSE_IO_IMPORTERS_MILUV_IMPORTER_H_

#include <filesystem>

#include "io/importers/import_report.h"
#include "io/importers/vio_synthesis.h"

namespace swarmfuse::importers {

inline constexpr const char* kMiluvDefaultSequence = "cirObstacles_3_random_0";
// Mocap rows closer than this fraction of the median period to the previous
// one are reception-time jitter and dropped (DropJitteredGroundTruth).
inline constexpr double kMocapMinPeriodFraction = 0.75;

struct MiluvOptions {
  // A sequence directory (holding ifo001/, ifo002/, …), or the MiLUV root
  // holding `sequence`.
  std::filesystem::path src;
  std::string sequence = kMiluvDefaultSequence;
  // Tag lever arms; empty: config/uwb/tags.yaml next to the sequence.
  std::filesystem::path tags_file;
  // Use `range_raw` instead of the calibrated `range`.
  bool raw_range = false;
  VioSynthesisOptions vio;
  // Keep only the first this many seconds; 0 keeps everything.
  double max_duration_s = 0.0;
  // The ranges to the fixed anchors of config/uwb/anchors.yaml, with the
  // anchors as one node (kMiluvAnchorNode, LogMeta::anchors) whose antennas
  // are the anchors at their surveyed positions.
  bool anchors = true;
  // The constellation of anchors.yaml surveyed for the sequence ("0" for
  // cirObstacles_3_random_0, per the MiLUV devkit).
  std::string anchor_constellation = "0";
  ProgressFn progress;
};

// The node id of the anchors (MiLUV's drone ids are 1–3, its anchor ids 0–5).
inline constexpr DroneId kMiluvAnchorNode = 100;

// Reads the sequence. Throws io::LogError (file, line, column) on malformed
// input and std::runtime_error on missing directories.
ImportResult ImportMiluv(const MiluvOptions& options);

}  // namespace swarmfuse::importers

#endif  // SWARMFUSE_IO_IMPORTERS_MILUV_IMPORTER_H_
