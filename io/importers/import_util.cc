#include "io/importers/import_util.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "io/importers/stream_cleaning.h"

namespace swarmfuse::importers {
namespace {

bool SamePose(const Eigen::Vector3d& pa, const Eigen::Quaterniond& qa, const Eigen::Vector3d& pb,
              const Eigen::Quaterniond& qb) {
  return pa == pb && qa.coeffs() == qb.coeffs();
}

// NaN == NaN for the optional fields of a row.
bool SameValue(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

template <typename Row>
void Crop(std::vector<Row>& rows, Time t_end) {
  rows.erase(
      std::remove_if(rows.begin(), rows.end(), [t_end](const Row& r) { return r.t > t_end; }),
      rows.end());
}

template <typename Row>
void Earliest(const std::vector<Row>& rows, Time& t) {
  for (const Row& r : rows) t = std::min(t, r.t);
}

}  // namespace

void CleanGroundTruth(std::vector<GroundTruthSample>& rows, StreamStats& stats) {
  const auto less = [](const GroundTruthSample& a, const GroundTruthSample& b) {
    return std::tie(a.t, a.drone) < std::tie(b.t, b.drone);
  };
  stats.duplicates += SortAndDropDuplicates(
      rows, less, [](const auto& a, const auto& b) { return SamePose(a.p, a.q, b.p, b.q); });
  stats.conflicts += KeepOnePerClass(rows, less, /*keep_last=*/false);
  stats.kept = rows.size();
}

void CleanVio(std::vector<VioSample>& rows, StreamStats& stats) {
  const auto less = [](const VioSample& a, const VioSample& b) {
    return std::tie(a.t, a.drone) < std::tie(b.t, b.drone);
  };
  stats.duplicates += SortAndDropDuplicates(rows, less, [](const auto& a, const auto& b) {
    return SamePose(a.p, a.q, b.p, b.q) && a.v == b.v;
  });
  stats.conflicts += KeepOnePerClass(rows, less, /*keep_last=*/false);
  stats.kept = rows.size();
}

void DropJitteredGroundTruth(std::vector<GroundTruthSample>& rows, double min_fraction,
                             StreamStats& stats) {
  std::map<DroneId, std::vector<double>> periods;
  std::map<DroneId, Time> last;
  for (const GroundTruthSample& g : rows) {
    auto it = last.find(g.drone);
    if (it != last.end()) periods[g.drone].push_back(g.t - it->second);
    last[g.drone] = g.t;
  }
  std::map<DroneId, double> min_gap;
  for (auto& [d, p] : periods) {
    std::nth_element(p.begin(), p.begin() + p.size() / 2, p.end());
    min_gap[d] = min_fraction * p[p.size() / 2];
  }
  last.clear();
  size_t dropped = 0;
  std::vector<GroundTruthSample> kept;
  kept.reserve(rows.size());
  for (GroundTruthSample& g : rows) {
    auto it = last.find(g.drone);
    if (it != last.end() && g.t - it->second < min_gap[g.drone]) {
      ++dropped;
      continue;
    }
    last[g.drone] = g.t;
    kept.push_back(std::move(g));
  }
  rows.swap(kept);
  stats.dropped[fmt::format("stamped < {:.2g} period after the previous row (jitter)",
                            min_fraction)] += dropped;
  stats.kept = rows.size();
}

void CleanUwb(std::vector<UwbRange>& rows, StreamStats& stats) {
  const auto less = [](const UwbRange& a, const UwbRange& b) {
    return std::tie(a.t, a.from, a.to, a.from_antenna, a.to_antenna) <
           std::tie(b.t, b.from, b.to, b.from_antenna, b.to_antenna);
  };
  stats.duplicates += SortAndDropDuplicates(rows, less, [](const UwbRange& a, const UwbRange& b) {
    return a.range_m == b.range_m && SameValue(a.std_m, b.std_m) &&
           SameValue(a.power_dbm, b.power_dbm);
  });
  stats.conflicts += KeepOnePerClass(rows, less, /*keep_last=*/false);
  stats.kept = rows.size();
}

void CleanDetections(std::vector<Detection>& rows, StreamStats& stats) {
  const auto less = [](const Detection& a, const Detection& b) {
    return std::tie(a.t, a.observer, a.target) < std::tie(b.t, b.observer, b.target);
  };
  stats.duplicates += SortAndDropDuplicates(rows, less, [](const Detection& a, const Detection& b) {
    return a.p == b.p && a.cov == b.cov;
  });
  stats.kept = rows.size();
}

Time EarliestTime(const SwarmLog& log) {
  Time t = std::numeric_limits<Time>::infinity();
  Earliest(log.groundtruth, t);
  Earliest(log.vio, t);
  Earliest(log.uwb, t);
  Earliest(log.detections, t);
  return std::isfinite(t) ? t : 0.0;
}

void CropLog(SwarmLog& log, Time t_end) {
  Crop(log.groundtruth, t_end);
  Crop(log.vio, t_end);
  Crop(log.uwb, t_end);
  Crop(log.detections, t_end);
  Crop(log.heights, t_end);
}

std::string DescribeVio(const VioSynthesisOptions& o, const VioSynthesisInfo& info) {
  std::string lengths, drifts;
  for (const auto& [id, l] : info.path_length_m) {
    const auto it = info.end_drift_m.find(id);
    lengths += fmt::format("{}{}: {:.1f} m", lengths.empty() ? "" : ", ", id, l);
    if (it != info.end_drift_m.end()) {
      // A drone that barely moved has no meaningful drift per distance.
      drifts += fmt::format("{}{}: {:.3f} m{}", drifts.empty() ? "" : ", ", id, it->second,
                            l >= 1.0 ? fmt::format(" ({:.2f}%)", 100.0 * it->second / l) : "");
    }
  }
  return fmt::format(
      "VIO synthesized from ground truth (seed {}): position random walk σ = {:.4f} m/√m "
      "(RMS {:.2f}% of the mean path length at the end), yaw {:.2f}°/√min, {}; path lengths {}; "
      "realized drift at the end {}",
      o.seed, info.pos_drift_m_per_sqrt_m,
      info.mean_path_length_m > 0
          ? 100.0 * info.pos_drift_m_per_sqrt_m * std::sqrt(3.0 / info.mean_path_length_m)
          : 0.0,
      o.yaw_drift_deg_per_sqrt_min,
      o.rate_hz > 0 ? fmt::format("resampled at {} Hz", o.rate_hz) : "at the ground-truth times",
      lengths, drifts);
}

}  // namespace swarmfuse::importers
