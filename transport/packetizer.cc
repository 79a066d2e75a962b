#include "transport/packetizer.h"

#include <algorithm>
#include <stdexcept>

namespace swarmfuse::transport {

Packetizer::Packetizer(DroneId self, std::vector<BroadcastMessage> own, PacketizerOptions options)
    : self_(self), own_(std::move(own)), options_(options) {
  if (options_.max_ranges < 1 || options_.max_ranges > kMaxRangesPerPacket ||
      options_.max_detections < 1 || options_.max_detections > kMaxDetectionsPerPacket) {
    throw std::invalid_argument("packetizer: per-packet limits must be in [1, wire limit]");
  }
  for (const auto& m : own_) {
    if (m.sender != self_) throw std::invalid_argument("packetizer: a message of another drone");
  }
  pending_.sender = self_;
}

void Packetizer::Push(BroadcastMessage m) {
  if (m.sender != self_) throw std::invalid_argument("packetizer: a message of another drone");
  const auto at = std::upper_bound(own_.begin() + cursor_, own_.end(), m.t,
                                   [](Time t, const BroadcastMessage& x) { return t < x.t; });
  own_.insert(at, std::move(m));
}

void Packetizer::SkipBefore(Time t) {
  while (cursor_ < own_.size() && own_[cursor_].t < t) ++cursor_;
}

void Packetizer::Emit(std::vector<Packet>* out) {
  pending_.seq = next_seq_++;
  if (!pending_.vio) {
    pending_.t = -1e300;
    for (const auto& r : pending_.ranges) pending_.t = std::max(pending_.t, r.t);
    for (const auto& d : pending_.detections) pending_.t = std::max(pending_.t, d.t);
    for (const auto& h : pending_.heights) pending_.t = std::max(pending_.t, h.t);
  }
  out->push_back(std::move(pending_));
  pending_ = Packet{};
  pending_.sender = self_;
}

void Packetizer::Due(Time now, std::vector<Packet>* out) {
  while (cursor_ < own_.size() && own_[cursor_].t <= now) {
    const BroadcastMessage& m = own_[cursor_++];
    if (Empty()) oldest_pending_ = m.t;
    if (const auto* v = std::get_if<VioSample>(&m.payload)) {
      pending_.vio = *v;
      pending_.t = v->t;
      Emit(out);
      continue;
    }
    if (const auto* r = std::get_if<UwbRange>(&m.payload)) pending_.ranges.push_back(*r);
    if (const auto* d = std::get_if<Detection>(&m.payload)) pending_.detections.push_back(*d);
    if (const auto* h = std::get_if<HeightSample>(&m.payload)) pending_.heights.push_back(*h);
    if (static_cast<int>(pending_.ranges.size()) >= options_.max_ranges ||
        static_cast<int>(pending_.detections.size()) >= options_.max_detections ||
        static_cast<int>(pending_.heights.size()) >= kMaxHeightsPerPacket) {
      Emit(out);
    }
  }
  const bool last = cursor_ >= own_.size();
  if (!Empty() && (last || now - oldest_pending_ >= options_.max_hold_s)) Emit(out);
}

}  // namespace swarmfuse::transport
