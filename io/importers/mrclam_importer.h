// UTIAS MRCLAM (Leung et al., IJRR 2011): five ground robots with wheel
// odometry, a camera measuring range and bearing to the others' barcodes,
// and Vicon ground truth. See docs/datasets.md.
#ifndef SWARMFUSE_IO_IMPORTERS_MRCLAM_IMPORTER_H_
#define SWARMFUSE_IO_IMPORTERS_MRCLAM_IMPORTER_H_

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "io/importers/import_report.h"

namespace swarmfuse::importers {

inline constexpr const char* kMrclamDefaultSequence = "MRCLAM_Dataset6";

// The wheel odometry's yaw drift, as the estimator's VIO noise models it
// (estimator.vio_noise.c_psi, rad² per metre): the robust variance per metre
// of the odometry's yaw change minus the truth's over 5 s windows of
// Dataset6 (5.6e-3 over 2 s, 1.4e-2 over 10 s; docs/datasets.md). The VIO
// default, 3e-6, is 3000× too confident for it.
inline constexpr double kMrclamOdometryYawVarPerM = 1e-2;

// Camera noise, fitted to the robot-to-robot measurements of Dataset6 against
// ground truth: robust σ (1.4826·MAD) in ten true-range bins, then σ_r = a + b·r
// by weighted least squares (docs/datasets.md).
struct MrclamNoise {
  double range_sigma_m = 0.005;  // σ_r = range_sigma_m + range_sigma_per_m · r
  double range_sigma_per_m = 0.038;
  double bearing_sigma_rad = 0.0066;
  double z_sigma_m = 0.01;  // the robots are planar: z is known to about this
};

struct MrclamOptions {
  // A dataset directory (RobotN_*.dat, Barcodes.dat) or the MRCLAM root
  // holding `sequence`.
  std::filesystem::path src;
  std::string sequence = kMrclamDefaultSequence;
  MrclamNoise noise;
  // Also write each robot-to-robot camera range as a UWB-like range.
  bool range_as_uwb = false;
  // Odometry output at most this rate (integration always uses every row);
  // 0 keeps every row.
  double vio_rate_hz = 0.0;
  double max_duration_s = 0.0;
  ProgressFn progress;
};

ImportResult ImportMrclam(const MrclamOptions& options);

// Covariance of p = (r cos β, r sin β, 0) from σ_r, σ_β and σ_z.
Eigen::Matrix3d RangeBearingCovariance(double range_m, double bearing_rad, double sigma_r,
                                       double sigma_b, double sigma_z);

}  // namespace swarmfuse::importers

#endif  // SWARMFUSE_IO_IMPORTERS_MRCLAM_IMPORTER_H_
