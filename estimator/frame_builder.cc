#include "estimator/frame_builder.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "estimator/vio_jump.h"

namespace swarmfuse {
namespace {

// Moves the measurements stamped at or before tf out of `pending`; those
// older than max_age are dropped, later ones wait for their frame.
template <typename M>
std::vector<M> TakeDue(std::vector<M>& pending, Time tf, double max_age) {
  std::vector<M> due, keep;
  for (auto& m : pending) {
    if (m.t > tf) {
      keep.push_back(std::move(m));
    } else if (m.t > tf - max_age) {
      due.push_back(std::move(m));
    }
  }
  pending.swap(keep);
  return due;
}

}  // namespace

void ValidateFrameOptions(const FrameOptions& options) {
  if (options.rate_hz <= 0) throw std::invalid_argument("frame_rate_hz must be > 0");
}

FrameBuilder::FrameBuilder(DroneId self, FrameOptions options)
    : self_(self), options_(std::move(options)) {
  ValidateFrameOptions(options_);
}

void FrameBuilder::OnMessage(const BroadcastMessage& msg) {
  if (const auto* v = std::get_if<VioSample>(&msg.payload)) {
    vio_[v->drone].Insert(Corrected(*v));
  } else if (const auto* r = std::get_if<UwbRange>(&msg.payload)) {
    if (r->from != r->to && std::isfinite(r->range_m)) pending_ranges_.push_back(*r);
  } else if (const auto* d = std::get_if<Detection>(&msg.payload)) {
    if (d->observer != d->target) pending_detections_.push_back(*d);
  } else if (const auto* h = std::get_if<HeightSample>(&msg.payload)) {
    if (std::isfinite(h->range_m)) pending_heights_.push_back(*h);
  }
}

std::optional<Time> FrameBuilder::NextDue(Time now) {
  const double dt = 1.0 / options_.rate_hz;
  if (next_t_ < 0) {
    auto it = vio_.find(self_);
    if (it == vio_.end() || it->second.empty()) return std::nullopt;
    next_t_ = std::ceil(it->second.Latest()->t / dt) * dt;
  }
  if (!(next_t_ <= now - options_.delay_s + 1e-9)) return std::nullopt;
  const Time t = next_t_;
  // Round to the tick grid so frame times never drift.
  next_t_ = std::round(next_t_ / dt + 1.0) * dt;
  return t;
}

std::optional<Frame> FrameBuilder::Build(Time tf) {
  const auto self_it = vio_.find(self_);
  if (self_it == vio_.end()) return std::nullopt;
  const auto self_vio =
      self_it->second.At(tf, options_.max_vio_gap_s, options_.max_vio_extrapolation_s);
  const double max_age = kJoinPeriods / options_.rate_hz + options_.join_margin_s;
  Frame f;
  f.t = tf;
  f.ranges = TakeDue(pending_ranges_, tf, max_age);
  f.detections = TakeDue(pending_detections_, tf, max_age);
  f.heights = TakeDue(pending_heights_, tf, max_age);
  if (!self_vio) return std::nullopt;

  f.vio[self_] = *self_vio;
  for (auto& [d, buf] : vio_) {
    if (d == self_) continue;
    auto s = buf.At(tf, options_.max_vio_gap_s, options_.max_vio_extrapolation_s);
    if (s) f.vio[d] = *s;
    buf.PruneBefore(tf - options_.vio_history_s);
  }
  self_it->second.PruneBefore(tf - options_.vio_history_s);
  return f;
}

std::optional<VioSample> FrameBuilder::VioAt(DroneId d, Time t, double max_extrapolation) const {
  auto it = vio_.find(d);
  if (it == vio_.end()) return std::nullopt;
  return it->second.At(t, options_.max_vio_gap_s, max_extrapolation);
}

std::optional<VioSample> FrameBuilder::VioAt(DroneId d, Time t) const {
  return VioAt(d, t, options_.max_vio_extrapolation_s);
}

VioSample FrameBuilder::Corrected(const VioSample& s) const {
  auto it = corrections_.find(s.drone);
  if (it == corrections_.end()) return s;
  auto c = it->second.upper_bound(s.t);  // the correction in force at s.t
  if (c == it->second.begin()) return s;
  return TransformedVio(s, std::prev(c)->second);
}

std::optional<VioJump> FrameBuilder::LocateJump(DroneId d, Time after, double min_step_m,
                                                double min_step_yaw_rad) const {
  auto it = vio_.find(d);
  if (it == vio_.end()) return std::nullopt;
  return LocateVioJump(it->second.samples(), after, min_step_m, min_step_yaw_rad,
                       options_.max_vio_gap_s);
}

void FrameBuilder::CorrectVio(DroneId d, Time from, const Pose4& C) {
  vio_[d].TransformFrom(from, C);
  auto& list = corrections_[d];
  auto c = list.upper_bound(from);
  const Pose4 before = c == list.begin() ? Pose4() : std::prev(c)->second;
  for (auto it = c; it != list.end(); ++it) it->second = C * it->second;
  list[from] = C * before;
}

}  // namespace swarmfuse
