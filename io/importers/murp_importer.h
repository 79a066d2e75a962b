// MURP (Fishberg et al., RA-L 2024, github.com/mit-acl/murp-datasets): three
// agents with six Nooploop LinkTrack UWB antennas each, ranges averaged over
// 1 s windows, mocap ground truth, no odometry. See docs/datasets.md.
#ifndef SWARMFUSE_IO_IMPORTERS_MURP_IMPORTER_H_
#define SWARMFUSE_IO_IMPORTERS_MURP_IMPORTER_H_

#include <Eigen/Core>
#include <filesystem>

#include "io/importers/import_report.h"
#include "io/importers/vio_synthesis.h"

namespace swarmfuse::importers {

// σ written with each range, from the errors against the truth measured on
// trials 13–17 (docs/datasets.md): mean range r vs the true centre distance,
// and one antenna pair's range vs its true distance.
inline constexpr double kMurpMeanRangeStdM = 0.16;
inline constexpr double kMurpPairRangeStdM = 0.25;
// σ per antenna-pair range for estimators that take the 36 of one second as
// independent: their common error (σ 0.15 m) is then counted once, 0.15·√36.
inline constexpr double kMurpPerAntennaIndependentStdM = 0.9;

// MURP's poses come at 1 Hz (one row per 1 s range average): VIO synthesized
// at those times alone is a 1 Hz odometry, slower than any real VIO and past
// the estimators' VIO gap limits. The results command resamples it at this
// rate (ground truth interpolated, as the evaluation does).
inline constexpr double kMurpVioRateHz = 100.0;

struct MurpOptions {
  // The MURP root (holding parsed/), parsed/ itself, or a trial directory.
  std::filesystem::path src;
  int trial = 13;
  // One range per antenna pair (36 per agent pair and second) with lever arms
  // fitted to the true pair distances, instead of the mean range r between
  // the agent centres.
  bool per_antenna = false;
  // Keep both A→B and B→A; by default only the lower id's file is used, as
  // the two directions are the same measurement (they differ by ~5 mm).
  bool both_directions = false;
  // σ of each range; 0: kMurpMeanRangeStdM or kMurpPairRangeStdM, or with
  // a calibration trial the σ left after its calibration.
  double uwb_std_m = 0.0;
  // When > 0 (mean range only): estimate each agent pair's range bias on
  // this trial against its ground truth and write it to
  // meta.range_calibration. The biases are stable across trials (+0.17,
  // +0.15, −0.11 m for pairs 1–2, 1–3, 2–3), so another trial calibrates
  // this one without using this one's truth. With per_antenna, the lever
  // arms are fitted on that trial's true pair distances instead of this
  // one's, and the bias is the median antenna-pair error there.
  int calibration_trial = 0;
  VioSynthesisOptions vio;
  double max_duration_s = 0.0;
  ProgressFn progress;
};

ImportResult ImportMurp(const MurpOptions& options);

// MURP's attitude: roll, pitch, yaw in degrees as R = Rx(roll)·Ry(pitch)·Rz(yaw)
// (world ← body). The lever-arm fit confirms this order (µm residuals,
// against mm for Rz·Ry·Rx).
Eigen::Matrix3d MurpRotation(double roll_deg, double pitch_deg, double yaw_deg);

}  // namespace swarmfuse::importers

#endif  // SWARMFUSE_IO_IMPORTERS_MURP_IMPORTER_H_
