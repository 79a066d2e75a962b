#include "estimator/vio_buffer.h"

#include <algorithm>

#include "estimator/vio_jump.h"

namespace swarmfuse {

void VioBuffer::Insert(const VioSample& s) {
  if (samples_.empty() || s.t > samples_.back().t) {
    samples_.push_back(s);
    return;
  }
  auto it = std::lower_bound(samples_.begin(), samples_.end(), s.t,
                             [](const VioSample& a, Time t) { return a.t < t; });
  if (it != samples_.end() && it->t == s.t) {
    *it = s;
  } else {
    samples_.insert(it, s);
  }
}

std::optional<VioSample> VioBuffer::At(Time t, double max_gap, double max_extrapolation) const {
  if (samples_.empty()) return std::nullopt;
  const VioSample& last = samples_.back();
  if (t >= last.t) {
    const double dt = t - last.t;
    if (dt > max_extrapolation) return std::nullopt;
    VioSample s = last;
    s.t = t;
    s.p += s.v * dt;
    return s;
  }
  auto it = std::lower_bound(samples_.begin(), samples_.end(), t,
                             [](const VioSample& a, Time x) { return a.t < x; });
  // A sample exactly at t is returned as is, even next to a gap.
  if (it->t == t) return *it;
  if (it == samples_.begin()) return std::nullopt;
  const VioSample& b = *it;
  const VioSample& a = *(it - 1);
  if (b.t - a.t > max_gap) return std::nullopt;
  const double u = (t - a.t) / (b.t - a.t);
  VioSample s = a;
  s.t = t;
  s.p = (1 - u) * a.p + u * b.p;
  s.v = (1 - u) * a.v + u * b.v;
  s.q = a.q.slerp(u, b.q);
  return s;
}

void VioBuffer::PruneBefore(Time t) {
  while (samples_.size() > 2 && samples_[1].t <= t) samples_.pop_front();
}

void VioBuffer::TransformFrom(Time t, const Pose4& C) {
  for (auto& s : samples_) {
    if (s.t >= t) s = TransformedVio(s, C);
  }
}

}  // namespace swarmfuse
