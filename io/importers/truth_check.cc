#include "io/importers/truth_check.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/pose4.h"

namespace swarmfuse::importers {

TruthTrack::TruthTrack(const std::vector<GroundTruthSample>& gt, double max_gap_s)
    : max_gap_s_(max_gap_s) {
  for (const GroundTruthSample& s : gt) tracks_[s.drone].push_back(s);
  for (auto& [id, track] : tracks_) {
    std::stable_sort(
        track.begin(), track.end(),
        [](const GroundTruthSample& a, const GroundTruthSample& b) { return a.t < b.t; });
  }
}

std::optional<TruthTrack::Pose> TruthTrack::At(DroneId drone, Time t) const {
  const auto it = tracks_.find(drone);
  if (it == tracks_.end() || it->second.empty()) return std::nullopt;
  const std::vector<GroundTruthSample>& g = it->second;
  if (t < g.front().t || t > g.back().t) return std::nullopt;
  auto hi = std::lower_bound(g.begin(), g.end(), t,
                             [](const GroundTruthSample& s, Time x) { return s.t < x; });
  if (hi->t == t) return Pose{hi->p, hi->q};
  const auto lo = hi - 1;
  const double dt = hi->t - lo->t;
  if (dt > max_gap_s_) return std::nullopt;
  const double f = (t - lo->t) / dt;
  return Pose{lo->p + f * (hi->p - lo->p), lo->q.slerp(f, hi->q).normalized()};
}

ErrorStats ComputeErrorStats(std::vector<double> e) {
  ErrorStats s;
  s.count = e.size();
  if (e.empty()) return s;
  const double n = static_cast<double>(e.size());
  double sum = 0, sq = 0;
  for (double v : e) sum += v;
  s.mean = sum / n;
  for (double v : e) sq += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(sq / n);
  const auto median = [](std::vector<double> v) {
    const size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + m, v.end());
    if (v.size() % 2 == 1) return v[m];
    return 0.5 * (v[m] + *std::max_element(v.begin(), v.begin() + m));
  };
  s.median = median(e);
  std::vector<double> dev(e.size()), abs(e.size());
  for (size_t i = 0; i < e.size(); ++i) {
    dev[i] = std::abs(e[i] - s.median);
    abs[i] = std::abs(e[i]);
  }
  s.robust_sigma = 1.4826 * median(dev);
  std::sort(abs.begin(), abs.end());
  s.p95_abs = abs[std::min(abs.size() - 1, static_cast<size_t>(0.95 * n))];
  s.max_abs = abs.back();
  return s;
}

std::string FormatErrorStats(const ErrorStats& s, int d) {
  if (s.count == 0) return "no samples";
  return fmt::format(
      "median {:+.{}f}, robust σ {:.{}f}, mean {:+.{}f}, σ {:.{}f}, 95% |e| < {:.{}f}, "
      "max |e| {:.{}f} (n {})",
      s.median, d, s.robust_sigma, d, s.mean, d, s.stddev, d, s.p95_abs, d, s.max_abs, d, s.count);
}

std::optional<double> UwbRangeError(const SwarmLog& log, const TruthTrack& truth,
                                    const UwbRange& u) {
  const auto arm = [&](DroneId id, int index) -> Eigen::Vector3d {
    const auto it = log.meta.antennas.find(id);
    if (it == log.meta.antennas.end() || index < 0 ||
        index >= static_cast<int>(it->second.size())) {
      return Eigen::Vector3d::Zero();
    }
    return it->second[index];
  };
  const auto a = truth.At(u.from, u.t), b = truth.At(u.to, u.t);
  if (!a || !b) return std::nullopt;
  const Eigen::Vector3d pa = a->p + a->q * arm(u.from, u.from_antenna);
  const Eigen::Vector3d pb = b->p + b->q * arm(u.to, u.to_antenna);
  return u.range_m - (pa - pb).norm();
}

std::vector<double> UwbRangeErrors(const SwarmLog& log, const TruthTrack& truth) {
  std::vector<double> out;
  out.reserve(log.uwb.size());
  for (const UwbRange& u : log.uwb) {
    if (const auto e = UwbRangeError(log, truth, u)) out.push_back(*e);
  }
  return out;
}

DetectionErrors ComputeDetectionErrors(const SwarmLog& log, const TruthTrack& truth) {
  DetectionErrors out;
  for (const Detection& d : log.detections) {
    if (d.target == kAnonymousDrone) continue;
    const auto o = truth.At(d.observer, d.t), g = truth.At(d.target, d.t);
    if (!o || !g) continue;
    const Eigen::Vector3d p_true = YawRotation(YawFromQuaternion(o->q)).transpose() * (g->p - o->p);
    out.position_m.push_back((d.p - p_true).norm());
    out.range_m.push_back(d.p.norm() - p_true.norm());
    out.bearing_rad.push_back(
        WrapAngle(std::atan2(d.p.y(), d.p.x()) - std::atan2(p_true.y(), p_true.x())));
    out.true_range_m.push_back(p_true.norm());
  }
  return out;
}

std::map<DroneId, double> PathLengths(const std::vector<GroundTruthSample>& gt) {
  std::map<DroneId, const GroundTruthSample*> last;
  std::map<DroneId, double> out;
  for (const GroundTruthSample& s : gt) {
    auto [it, inserted] = last.try_emplace(s.drone, &s);
    if (inserted) {
      out[s.drone] = 0.0;
      continue;
    }
    out[s.drone] += (s.p - it->second->p).norm();
    it->second = &s;
  }
  return out;
}

}  // namespace swarmfuse::importers
