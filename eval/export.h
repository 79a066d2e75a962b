// `swarmfuse export --format tum|kitti`: each ordered pair's relative
// trajectory ^{b_k}P_i and its ground truth, in the observer's yaw-aligned
// frame, at the same stamps, in the files evo reads (docs/eval.md, "Export
// for evo"). The samples are the ones eval scores, so evo_ape on the files
// reproduces eval's RMSEs.
#ifndef SWARMFUSE_EVAL_EXPORT_H_
#define SWARMFUSE_EVAL_EXPORT_H_

#include <filesystem>
#include <string>
#include <vector>

#include "eval/samples.h"

namespace swarmfuse::eval {

enum class TrajectoryFormat { kTum, kKitti };

struct ExportedPair {
  DroneId observer = 0, target = 0;
  size_t n = 0;
  std::string estimate_file, truth_file, times_file;  // names inside the directory
};

// One line of a TUM file: "t x y z qx qy qz qw", the quaternion a rotation
// about +z by yaw. Numbers in the shortest form that reads back exactly.
std::string TumLine(Time t, const Pose4& pose);
// One line of a KITTI file: the 3×4 matrix [R(ψ) | p], row-major.
std::string KittiLine(const Pose4& pose);

// Writes, for every pair with samples of `stream`, est_<k>_<i>.<ext> and
// (when the samples have truth) gt_<k>_<i>.<ext>, plus times_<k>_<i>.txt for
// KITTI (which has no stamps), and pairs.csv indexing them. Creates `dir`;
// every file is written under a temporary name and renamed when complete.
std::vector<ExportedPair> ExportTrajectories(const std::vector<ScoredSample>& samples,
                                             RelativeEstimate::Kind stream, TrajectoryFormat format,
                                             const std::filesystem::path& dir);

}  // namespace swarmfuse::eval

#endif  // SWARMFUSE_EVAL_EXPORT_H_
