#include "sim/comm_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace swarmfuse::sim {
namespace {

void CheckLink(const LinkOptions& l, const std::string& where) {
  if (!(l.loss_rate >= 0.0 && l.loss_rate <= 1.0)) {
    throw std::invalid_argument("CommOptions" + where + ": loss_rate must be in [0, 1]");
  }
  if (!(l.latency_ms >= 0.0) || !(l.jitter_ms >= 0.0) || !std::isfinite(l.latency_ms) ||
      !std::isfinite(l.jitter_ms)) {
    throw std::invalid_argument("CommOptions" + where +
                                ": latency_ms and jitter_ms must be finite and >= 0");
  }
  if (!(l.duplicate_rate >= 0.0 && l.duplicate_rate <= 1.0) ||
      !(l.reorder_rate >= 0.0 && l.reorder_rate <= 1.0) ||
      !(l.reorder_delay_ms >= 0.0 && l.reorder_delay_ms <= 1e6)) {
    throw std::invalid_argument("CommOptions" + where +
                                ": duplicate_rate and reorder_rate must be in [0, 1], "
                                "reorder_delay_ms in [0, 1e6]");
  }
}

}  // namespace

CommModel::CommModel(const CommOptions& opts, uint64_t seed) : opts_(opts), seed_(seed) {
  CheckLink(opts.link, "");
  for (const auto& [key, link] : opts.per_link) {
    CheckLink(link, " link " + std::to_string(key.first) + "->" + std::to_string(key.second));
  }
}

const LinkOptions& CommModel::Link(DroneId from, DroneId to) const {
  auto it = opts_.per_link.find({from, to});
  return it == opts_.per_link.end() ? opts_.link : it->second;
}

CommModel::LinkState& CommModel::State(DroneId from, DroneId to) {
  auto it = links_.find({from, to});
  if (it == links_.end()) {
    it = links_
             .emplace(std::make_pair(from, to),
                      LinkState{Rng(StreamSeed(seed_, Stream::kComm, from, to)),
                                Rng(StreamSeed(seed_, Stream::kCommFaults, from, to)),
                                -std::numeric_limits<double>::infinity()})
             .first;
  }
  return it->second;
}

std::optional<Time> CommModel::Arrival(DroneId from, DroneId to, Time t_sent) {
  if (from == to) return t_sent;
  LinkState& s = State(from, to);
  const LinkOptions& l = Link(from, to);
  const double u_loss = s.rng.Uniform();
  const double z = s.rng.Normal();
  if (u_loss < l.loss_rate) return std::nullopt;
  Time t = t_sent + 1e-3 * std::max(0.0, l.latency_ms + l.jitter_ms * z);
  if (l.reorder_rate > 0 && s.fault_rng.Uniform() < l.reorder_rate) {
    t += 1e-3 * l.reorder_delay_ms;
  } else if (opts_.preserve_order) {
    t = std::max(t, s.last_arrival);
  }
  s.last_arrival = std::max(s.last_arrival, t);
  return t;
}

std::optional<Time> CommModel::Duplicate(DroneId from, DroneId to, Time first_arrival) {
  const LinkOptions& l = Link(from, to);
  if (from == to || !(l.duplicate_rate > 0)) return std::nullopt;
  LinkState& s = State(from, to);
  if (!(s.fault_rng.Uniform() < l.duplicate_rate)) return std::nullopt;
  return first_arrival + 1e-3 * std::max(0.0, l.latency_ms + l.jitter_ms * s.fault_rng.Normal());
}

}  // namespace swarmfuse::sim
