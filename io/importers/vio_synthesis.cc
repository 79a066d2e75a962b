#include "io/importers/vio_synthesis.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "io/importers/truth_check.h"
#include "io/log_error.h"
#include "io/log_format.h"

namespace swarmfuse::importers {

sim::VioDriftOptions DriftOptions(const VioSynthesisOptions& o, double mean_path_length_m) {
  if (!(o.drift_fraction >= 0) || !(o.pos_drift_m_per_sqrt_m >= 0) ||
      !(o.yaw_drift_deg_per_sqrt_min >= 0) || !(o.rate_hz >= 0)) {
    throw std::invalid_argument("VIO synthesis options must be finite and >= 0");
  }
  sim::VioDriftOptions d;
  d.rate_hz = o.rate_hz;
  d.pos_drift_m_per_sqrt_m = o.pos_drift_m_per_sqrt_m > 0
                                 ? o.pos_drift_m_per_sqrt_m
                                 : o.drift_fraction * std::sqrt(mean_path_length_m / 3.0);
  d.yaw_drift_deg_per_sqrt_min = o.yaw_drift_deg_per_sqrt_min;
  return d;
}

std::vector<VioSample> SynthesizeSwarmVio(const std::vector<GroundTruthSample>& gt,
                                          const std::vector<DroneId>& drones,
                                          const VioSynthesisOptions& options,
                                          VioSynthesisInfo* info) {
  const std::map<DroneId, double> lengths = PathLengths(gt);
  double sum = 0;
  int n = 0;
  for (DroneId id : drones) {
    const auto it = lengths.find(id);
    if (it == lengths.end()) continue;
    sum += it->second;
    ++n;
  }
  const sim::VioDriftOptions drift = DriftOptions(options, n > 0 ? sum / n : 0.0);
  if (info) {
    info->pos_drift_m_per_sqrt_m = drift.pos_drift_m_per_sqrt_m;
    info->path_length_m = lengths;
    info->mean_path_length_m = n > 0 ? sum / n : 0.0;
  }
  std::vector<VioSample> out;
  for (DroneId id : drones) {
    sim::VioTrack track;
    try {
      track = sim::SynthesizeVioTrack(id, gt, drift, options.seed);
    } catch (const std::invalid_argument& e) {
      // Too few or unordered truth rows of one drone: an input error, named
      // as one (found by fuzz_import_murp).
      throw io::LogError({fmt::format("ground truth of drone {}", id), 0, "", e.what()});
    }
    if (info && !track.samples.empty()) {
      // vio_from_world[k] · truth_k = VIO_k, so the drift is how far the frame
      // moved since the start, seen at the last truth pose.
      const Pose4 vio_end = Pose4FromPose6(track.samples.back().p, track.samples.back().q);
      const Pose4 truth_end = track.vio_from_world.back().Inverse() * vio_end;
      const Pose4 predicted = track.vio_from_world.front() * truth_end;
      info->end_drift_m[id] = (vio_end.p() - predicted.p()).norm();
    }
    // Truth rows close in time but far apart make a speed no log may hold:
    // refuse here rather than write a log that fails its own validation
    // (found by fuzz_import_murp).
    for (const VioSample& v : track.samples) {
      if (!(v.v.cwiseAbs().maxCoeff() <= io::kMaxSpeedMps)) {
        throw io::LogError({fmt::format("ground truth of drone {}", id), 0, "t",
                            fmt::format("a speed of {:.4g} m/s at t = {:.9g} s, beyond the limit "
                                        "of {:g} m/s (docs/log-format.md): a corrupt position "
                                        "or stamp near this time?",
                                        v.v.norm(), v.t, io::kMaxSpeedMps)});
      }
    }
    out.insert(out.end(), track.samples.begin(), track.samples.end());
  }
  return out;
}

}  // namespace swarmfuse::importers
