#include "transport/inbox.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace swarmfuse::transport {

namespace {

double Quantile(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * v.size()));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

uint64_t LinkStats::Rejected() const {
  uint64_t n = 0;
  for (uint64_t c : rejected) n += c;
  return n;
}

nlohmann::json LinkStats::ToJson() const {
  nlohmann::json j;
  nlohmann::json by_sender = nlohmann::json::object();
  for (const auto& [d, s] : senders) {
    by_sender[std::to_string(d)] = {{"packets", s.packets},
                                    {"bytes", s.bytes},
                                    {"seq_gaps", s.seq_gaps},
                                    {"restarts", s.restarts},
                                    {"stage_lost", s.stage_lost},
                                    {"first_t", s.first_t},
                                    {"last_t", s.last_t},
                                    {"latency_ms_median", 1e3 * Quantile(s.latency_s, 0.5)},
                                    {"latency_ms_p95", 1e3 * Quantile(s.latency_s, 0.95)},
                                    {"latency_ms_max", 1e3 * Quantile(s.latency_s, 1.0)}};
  }
  j["senders"] = by_sender;
  nlohmann::json rej = nlohmann::json::object();
  for (int i = 0; i < kRejectCount; ++i) rej[RejectName(static_cast<Reject>(i))] = rejected[i];
  j["rejected"] = rej;
  j["rejected_total"] = Rejected();
  j["last_reject"] = last_reject;
  return j;
}

Inbox::Inbox(DecodeContext context, InboxOptions options)
    : context_(std::move(context)), options_(std::move(options)) {
  if (options_.use_comm_model) {
    sim::CommOptions comm = options_.comm;
    if (!options_.apply_loss) {
      comm.link.loss_rate = 0.0;
      for (auto& [link, o] : comm.per_link) o.loss_rate = 0.0;
    }
    comm_ = std::make_unique<sim::CommModel>(comm, options_.seed);
  }
}

void Inbox::Count(Reject why, std::string detail) {
  ++stats_.rejected[static_cast<int>(why)];
  stats_.last_reject = std::move(detail);
}

bool Inbox::CheckTime(const Packet& p, Time now) {
  if (std::abs(p.t - now) > options_.max_clock_skew_s) {
    Count(Reject::kClockSkew, fmt::format("drone {}: stamp {:.3f} s, {:.3f} s from this clock",
                                          p.sender, p.t, p.t - now));
    return false;
  }
  auto it = stats_.senders.find(p.sender);
  if (it != stats_.senders.end() && it->second.packets > 0 && p.t < it->second.last_t) {
    Count(Reject::kTimeBackwards,
          fmt::format("drone {}: stamp {:.6f} s after {:.6f} s", p.sender, p.t, it->second.last_t));
    return false;
  }
  return true;
}

void Inbox::Account(const Packet& p, size_t bytes, Time now) {
  SenderStats& s = stats_.senders[p.sender];
  if (s.packets == 0) {
    s.first_t = p.t;
  } else if (p.seq > s.last_seq) {
    s.seq_gaps += p.seq - s.last_seq - 1;
  } else {
    ++s.restarts;
  }
  ++s.packets;
  s.bytes += bytes;
  s.last_t = p.t;
  s.last_seq = p.seq;
  s.latency_s.push_back(static_cast<float>(now - p.t));
}

void Inbox::OnSample(const WireBroadcast& wire, Time now) {
  DecodeResult r = Decode(wire, context_);
  std::lock_guard<std::mutex> lock(mu_);
  if (!r.packet) {
    Count(r.reject, std::move(r.detail));
    return;
  }
  const Packet& p = *r.packet;
  if (!CheckTime(p, now)) return;
  Account(p, SerializedSize(p.ranges.size(), p.detections.size(), p.heights.size()), now);
  Time at = now;
  if (comm_) {
    const std::optional<Time> arrival = comm_->Arrival(p.sender, context_.self, p.t);
    if (!arrival) {
      ++stats_.senders[p.sender].stage_lost;
      return;
    }
    at = now + std::max(0.0, *arrival - p.t);
  }
  queue_.push({at, order_++, p.Messages()});
}

std::vector<BroadcastMessage> Inbox::TakeDue(Time now) {
  std::vector<BroadcastMessage> out;
  std::lock_guard<std::mutex> lock(mu_);
  while (!queue_.empty() && queue_.top().at <= now + 1e-9) {
    const auto& m = queue_.top().messages;
    out.insert(out.end(), m.begin(), m.end());
    queue_.pop();
  }
  return out;
}

LinkStats Inbox::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

}  // namespace swarmfuse::transport
