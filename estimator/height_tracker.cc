#include "estimator/height_tracker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace swarmfuse {

void ValidateHeightOptions(const HeightOptions& o) {
  if (!(o.sigma_m > 0) || !std::isfinite(o.sigma_m)) {
    throw std::invalid_argument("height_sigma_m must be > 0");
  }
  if (!(o.max_gap_s >= 0)) throw std::invalid_argument("height_max_gap_s must be >= 0");
  if (o.min_floor_samples < 1) throw std::invalid_argument("height_min_floor_samples must be >= 1");
  if (!(o.floor_window_s > 0)) throw std::invalid_argument("height_floor_window_s must be > 0");
  MakeLoss(o.loss);  // throws on a bad scale
}

HeightTracker::HeightTracker(HeightOptions options) : options_(std::move(options)) {
  ValidateHeightOptions(options_);
}

void HeightTracker::Add(const std::vector<HeightSample>& samples, const FrameBuilder& frames) {
  if (!options_.use) return;
  for (const HeightSample& s : samples) {
    const std::optional<VioSample> vio = frames.VioAt(s.drone, s.t);
    if (!vio) continue;
    const double sigma = std::isfinite(s.std_m) && s.std_m > 0 ? s.std_m : options_.sigma_m;
    std::deque<Entry>& list = samples_[s.drone];
    // Frames hand samples over in stamp order per drone; keep it so.
    if (!list.empty() && s.t < list.back().t) continue;
    list.push_back({s.t, s.range_m, sigma, vio->p.z()});
    while (list.front().t < s.t - options_.floor_window_s) list.pop_front();
  }
}

std::optional<double> HeightTracker::Floor(DroneId d) const {
  auto it = samples_.find(d);
  if (it == samples_.end() || static_cast<int>(it->second.size()) < options_.min_floor_samples) {
    return std::nullopt;
  }
  std::vector<double> f;
  f.reserve(it->second.size());
  for (const Entry& e : it->second) f.push_back(e.z_vio - e.range_m);
  const size_t mid = f.size() / 2;
  std::nth_element(f.begin(), f.begin() + mid, f.end());
  return f[mid];
}

std::map<DroneId, double> HeightTracker::Floors() const {
  std::map<DroneId, double> out;
  for (const auto& [d, list] : samples_) {
    if (const auto f = Floor(d)) out[d] = *f;
  }
  return out;
}

std::optional<std::pair<double, double>> HeightTracker::HeightAt(DroneId d, Time t,
                                                                 double z_vio_t) const {
  auto it = samples_.find(d);
  if (it == samples_.end() || it->second.empty()) return std::nullopt;
  const std::deque<Entry>& list = it->second;
  auto next =
      std::lower_bound(list.begin(), list.end(), t, [](const Entry& e, Time x) { return e.t < x; });
  const Entry* best = nullptr;
  if (next != list.end()) best = &*next;
  if (next != list.begin()) {
    const Entry& prev = *std::prev(next);
    if (!best || t - prev.t < best->t - t) best = &prev;
  }
  if (std::abs(best->t - t) > options_.max_gap_s) return std::nullopt;
  return std::make_pair(best->range_m + (z_vio_t - best->z_vio), best->sigma_m);
}

}  // namespace swarmfuse
