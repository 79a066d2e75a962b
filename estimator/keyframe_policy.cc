#include "estimator/keyframe_policy.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "core/enum_names.h"

namespace swarmfuse {
namespace {

constexpr EnumName<HoverPruningOptions::RangePolicy> kRangePolicyNames[] = {
    {HoverPruningOptions::RangePolicy::kDrop, "drop"},
    {HoverPruningOptions::RangePolicy::kMerge, "merge"}};

}  // namespace

HoverPruningOptions::RangePolicy ParseRangePolicy(std::string_view name) {
  return ParseEnum(kRangePolicyNames, name, "range policy");
}

std::string RangePolicyName(HoverPruningOptions::RangePolicy policy) {
  return EnumToName(kRangePolicyNames, policy);
}

void ValidateKeyframeOptions(const KeyframeOptions& options) {
  if (options.window_size < 2) throw std::invalid_argument("window_size must be ≥ 2");
  if (options.td1_m > options.td0_m) {
    throw std::invalid_argument("keyframes: td1_m must not exceed td0_m");
  }
}

KeyframePolicy::KeyframePolicy(DroneId self, KeyframeOptions keyframes, HoverPruningOptions pruning)
    : self_(self), keyframes_(std::move(keyframes)), pruning_(std::move(pruning)) {
  ValidateKeyframeOptions(keyframes_);
}

bool KeyframePolicy::IsKeyframe(const Window& window, Time tf,
                                const std::map<DroneId, VioSample>& vio,
                                const std::vector<Detection>& detections) const {
  if (window.empty()) return true;
  const Keyframe& last = window.back();
  for (const auto& [d, s] : vio) {
    if (!window.Contains(d)) return true;
  }
  // The paper's rules look at drone k only; with any_drone_motion they apply
  // to every drone, so the window also advances while k hovers.
  for (const auto& [d, s] : vio) {
    if (d != self_ && !keyframes_.any_drone_motion) continue;
    auto it = last.vio.find(d);
    if (it == last.vio.end()) continue;
    const double moved = (s.p - it->second.p).norm();
    if (moved > keyframes_.td0_m) return true;
    if (moved > keyframes_.td1_m) {
      for (const auto& det : detections) {
        if (det.observer == d || det.target == d) return true;
      }
    }
  }
  return keyframes_.max_interval_s > 0 && tf - last.t >= keyframes_.max_interval_s - 1e-9;
}

bool KeyframePolicy::Hovers(DroneId d, const VariableAnchor& v, const VioSample& s,
                            const std::optional<Eigen::Vector3d>& self_p) const {
  if (!pruning_.enabled) return false;
  const Pose4 delta = Between(ToPose4(v.vio), ToPose4(s));
  if (delta.p().norm() >= pruning_.max_displacement_m) return false;
  if (std::abs(delta.yaw()) >= pruning_.max_yaw_change_rad) return false;
  if (pruning_.max_span_s > 0 && s.t - v.vio.t > pruning_.max_span_s + 1e-9) return false;
  if (d == self_ || pruning_.max_self_motion_m <= 0) return true;
  return self_p && v.self_p && (*self_p - *v.self_p).norm() <= pruning_.max_self_motion_m;
}

}  // namespace swarmfuse
