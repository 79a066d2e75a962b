#include "sim/faults.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>

#include "core/pose4.h"
#include "sim/random.h"

namespace swarmfuse::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::pair<Time, Time> VioSpan(const SwarmLog& log) {
  Time t0 = std::numeric_limits<Time>::infinity(), t1 = -t0;
  for (const VioSample& s : log.vio) {
    t0 = std::min(t0, s.t);
    t1 = std::max(t1, s.t);
  }
  return log.vio.empty() ? std::make_pair(0.0, 0.0) : std::make_pair(t0, t1);
}

// A fault time since the log start, NaN meaning mid flight, in log time.
Time At(const SwarmLog& log, double since_start_s) {
  const auto [t0, t1] = VioSpan(log);
  return std::isnan(since_start_s) ? 0.5 * (t0 + t1) : t0 + since_start_s;
}

// Rows involving the lost drone in [from, until) go.
void DropLostDrone(SwarmLog& log, DroneId d, Time from, Time until) {
  const auto gone = [&](Time t) { return t >= from && t < until; };
  auto& v = log.vio;
  v.erase(std::remove_if(v.begin(), v.end(),
                         [&](const VioSample& s) { return s.drone == d && gone(s.t); }),
          v.end());
  auto& u = log.uwb;
  u.erase(
      std::remove_if(u.begin(), u.end(),
                     [&](const UwbRange& r) { return (r.from == d || r.to == d) && gone(r.t); }),
      u.end());
  auto& det = log.detections;
  det.erase(std::remove_if(det.begin(), det.end(),
                           [&](const Detection& x) {
                             return (x.observer == d || x.target == d) && gone(x.t);
                           }),
            det.end());
}

void AddUwbOutliers(std::vector<UwbRange>& uwb, double rate, Rng& rng) {
  for (UwbRange& r : uwb) {
    const double u = rng.Uniform(), e = rng.Exponential(0.35);
    if (u < rate) r.range_m += std::min(0.3 + e, 1.5);
  }
}

void AddFalsePositives(SwarmLog& log, double rate, Rng& rng) {
  std::vector<Detection> out;
  out.reserve(log.detections.size() * (1 + rate) + 16);
  const std::vector<DroneId>& ids = log.meta.drones;
  for (const Detection& d : log.detections) {
    out.push_back(d);
    const double u = rng.Uniform(), az = rng.Uniform(-35, 35) * kDeg;
    const double el = rng.Uniform(-25, 25) * kDeg, r = rng.Uniform(0.5, 6.0);
    const uint64_t k = rng.Index(ids.size() > 1 ? ids.size() - 1 : 1);
    if (!(u < rate) || ids.size() < 2) continue;
    Detection fp = d;
    fp.p =
        r * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    if (d.target != kAnonymousDrone) {
      // A wrong name: any drone but the observer.
      std::vector<DroneId> others;
      for (DroneId id : ids) {
        if (id != d.observer) others.push_back(id);
      }
      fp.target = others[std::min<uint64_t>(k, others.size() - 1)];
    }
    out.push_back(fp);
  }
  log.detections = std::move(out);
}

std::map<DroneId, double> Shifts(const std::vector<DroneId>& ids, double offset_ms) {
  std::map<DroneId, double> shift;
  for (size_t i = 0; i < ids.size(); ++i) {
    const double f = ids.size() > 1 ? static_cast<double>(i) / (ids.size() - 1) - 0.5 : 0.0;
    shift[ids[i]] = 1e-3 * offset_ms * f;
  }
  return shift;
}

void ShiftClocks(SwarmLog& log, double offset_ms) {
  std::map<DroneId, double> shift = Shifts(log.meta.drones, offset_ms);
  for (VioSample& s : log.vio) s.t += shift[s.drone];
  for (UwbRange& r : log.uwb) r.t += shift[r.from];
  for (Detection& d : log.detections) d.t += shift[d.observer];
  // Keep the in-memory order of the reader: (t, id).
  std::stable_sort(log.vio.begin(), log.vio.end(), [](const VioSample& a, const VioSample& b) {
    return std::tie(a.t, a.drone) < std::tie(b.t, b.drone);
  });
  std::stable_sort(log.uwb.begin(), log.uwb.end(), [](const UwbRange& a, const UwbRange& b) {
    return std::tie(a.t, a.from, a.to) < std::tie(b.t, b.from, b.to);
  });
  std::stable_sort(
      log.detections.begin(), log.detections.end(), [](const Detection& a, const Detection& b) {
        return std::tie(a.t, a.observer, a.target) < std::tie(b.t, b.observer, b.target);
      });
}

// From `at` on, drone d's VIO jumps by `jump_m` along x, or restarts at the
// origin with zero yaw (`reset`), as a VIO that lost and regained tracking.
void VioFault(std::vector<VioSample>& vio, DroneId d, Time at, double jump_m, bool reset) {
  std::optional<Pose4> reset_frame;  // the pose the VIO restarts from
  for (VioSample& s : vio) {
    if (s.drone != d || s.t < at) continue;
    if (reset) {
      if (!reset_frame) reset_frame = Pose4FromPose6(s.p, s.q);
      const Eigen::Matrix3d R =
          Eigen::AngleAxisd(-reset_frame->yaw(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      s.p = R * (s.p - reset_frame->p());
      s.q = Eigen::Quaterniond(R) * s.q;
      s.v = R * s.v;
    }
    s.p.x() += jump_m;
  }
}

}  // namespace

bool FaultOptions::Any() const {
  return (loss_rate && *loss_rate > 0) || duplicate_rate > 0 || reorder_rate > 0 ||
         lost_drone.has_value() || uwb_outlier_rate > 0 || false_positive_rate > 0 ||
         clock_offset_ms != 0 || (vio_drone && (vio_jump_m != 0 || vio_reset));
}

std::optional<DroneId> FaultOptions::FaultyDrone() const {
  if (lost_drone) return lost_drone;
  if (vio_drone && (vio_jump_m != 0 || vio_reset)) return vio_drone;
  return std::nullopt;
}

std::string FaultOptions::Describe() const {
  std::vector<std::string> parts;
  const auto when = [](double s) {
    return std::isnan(s) ? std::string("mid flight") : fmt::format("{:g} s", s);
  };
  if (loss_rate) parts.push_back(fmt::format("loss {:g}%", 100 * *loss_rate));
  if (duplicate_rate > 0) parts.push_back(fmt::format("duplicates {:g}%", 100 * duplicate_rate));
  if (reorder_rate > 0) {
    parts.push_back(
        fmt::format("reordered {:g}% (+{:g} ms)", 100 * reorder_rate, reorder_delay_ms));
  }
  if (lost_drone) {
    parts.push_back(fmt::format(
        "drone {} lost at {}{}", *lost_drone, when(lost_at_s),
        back_after_s > 0 ? fmt::format(", back {:g} s later", back_after_s) : std::string()));
  }
  if (uwb_outlier_rate > 0) parts.push_back(fmt::format("UWB NLOS {:g}%", 100 * uwb_outlier_rate));
  if (false_positive_rate > 0) {
    parts.push_back(fmt::format("false detections {:g}%", 100 * false_positive_rate));
  }
  if (clock_offset_ms != 0) parts.push_back(fmt::format("clock offsets {:g} ms", clock_offset_ms));
  if (vio_drone && vio_jump_m != 0) {
    parts.push_back(
        fmt::format("VIO jump {:g} m on drone {} at {}", vio_jump_m, *vio_drone, when(fault_at_s)));
  }
  if (vio_drone && vio_reset) {
    parts.push_back(fmt::format("VIO reset on drone {} at {}", *vio_drone, when(fault_at_s)));
  }
  if (parts.empty()) return "clean";
  std::string s;
  for (const std::string& p : parts) s += (s.empty() ? "" : ", ") + p;
  return s;
}

void CheckFaultOptions(const FaultOptions& f, const SwarmLog& log) {
  const auto rate = [](double r, const char* name) {
    if (!(r >= 0 && r <= 1)) throw std::invalid_argument(fmt::format("{} must be in [0, 1]", name));
  };
  if (f.loss_rate) rate(*f.loss_rate, "loss");
  rate(f.duplicate_rate, "duplicates");
  rate(f.reorder_rate, "reorder");
  rate(f.uwb_outlier_rate, "uwb_outliers");
  rate(f.false_positive_rate, "false_positives");
  const auto drone = [&](const std::optional<DroneId>& d, const char* name) {
    if (d &&
        std::find(log.meta.drones.begin(), log.meta.drones.end(), *d) == log.meta.drones.end()) {
      throw std::invalid_argument(fmt::format("{}: the log has no drone {}", name, *d));
    }
  };
  drone(f.lost_drone, "lost_drone");
  drone(f.vio_drone, "vio_drone");
  for (double t : {f.lost_at_s, f.fault_at_s, f.back_after_s, f.reorder_delay_ms}) {
    if (!std::isnan(t) && !(t >= 0 && t <= 1e6)) {
      throw std::invalid_argument("fault times must be in [0, 1e6] s");
    }
  }
  if (!std::isfinite(f.clock_offset_ms) || std::abs(f.clock_offset_ms) > 1e6 ||
      !std::isfinite(f.vio_jump_m) || std::abs(f.vio_jump_m) > 1e4) {
    throw std::invalid_argument("clock_offset_ms and vio_jump_m must be finite and plausible");
  }
}

std::map<DroneId, double> ClockShifts(const FaultOptions& f, const SwarmLog& log) {
  if (f.clock_offset_ms == 0) return {};
  return Shifts(log.meta.drones, f.clock_offset_ms);
}

double FaultTime(const FaultOptions& f, const SwarmLog& log) {
  if (f.lost_drone) return At(log, f.lost_at_s);
  if (f.vio_drone && (f.vio_jump_m != 0 || f.vio_reset)) return At(log, f.fault_at_s);
  return kUnknown;
}

SwarmLog ApplyFaults(const SwarmLog& clean, const FaultOptions& f, uint64_t seed) {
  CheckFaultOptions(f, clean);
  SwarmLog log = clean;
  if (f.uwb_outlier_rate > 0) {
    Rng rng(StreamSeed(seed, Stream::kFaults, 1));
    AddUwbOutliers(log.uwb, f.uwb_outlier_rate, rng);
  }
  if (f.false_positive_rate > 0) {
    Rng rng(StreamSeed(seed, Stream::kFaults, 2));
    AddFalsePositives(log, f.false_positive_rate, rng);
  }
  if (f.vio_drone && (f.vio_jump_m != 0 || f.vio_reset)) {
    VioFault(log.vio, *f.vio_drone, At(clean, f.fault_at_s), f.vio_jump_m, f.vio_reset);
  }
  if (f.lost_drone) {
    const Time from = At(clean, f.lost_at_s);
    const Time until =
        f.back_after_s > 0 ? from + f.back_after_s : std::numeric_limits<Time>::infinity();
    DropLostDrone(log, *f.lost_drone, from, until);
  }
  if (f.clock_offset_ms != 0) ShiftClocks(log, f.clock_offset_ms);
  return log;
}

}  // namespace swarmfuse::sim
