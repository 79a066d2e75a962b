#include "estimator/window.h"

namespace swarmfuse {

std::optional<VariableKey> Window::NewestVariable(DroneId d) const {
  for (auto it = keyframes_.rbegin(); it != keyframes_.rend(); ++it) {
    auto v = it->var.find(d);
    if (v != it->var.end()) return v->second;
  }
  return std::nullopt;
}

bool Window::Contains(DroneId d) const {
  for (const auto& kf : keyframes_) {
    if (kf.var.count(d)) return true;
  }
  return false;
}

const Keyframe* Window::PreviousWith(const Keyframe& kf, DroneId d) const {
  const Keyframe* prev = nullptr;
  for (const auto& k : keyframes_) {
    if (k.id >= kf.id) break;
    if (k.var.count(d)) prev = &k;
  }
  return prev;
}

int Window::References(const VariableKey& key) const {
  int n = 0;
  for (const auto& kf : keyframes_) {
    auto v = kf.var.find(key.drone);
    n += v != kf.var.end() && v->second == key;
  }
  return n;
}

}  // namespace swarmfuse
