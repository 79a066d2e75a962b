// The receive path of one node, between DDS and its estimator:
//
//   DDS sample ─► Decode (codec.h) ─► time checks ─► delay stage ─► estimator
//                   └── rejected: counted by reason, dropped
//
// Time checks: a sender's stamps must not go backwards, and a packet must be
// stamped within max_clock_skew_s of the receiver's clock (a stamp of 1e300
// would otherwise stall the estimator).
//
// Delay stage: the link's latency and jitter (and, on loopback, its loss)
// come from sim::CommModel, the same model the in-process replay uses. A
// packet received at t_rx reaches the estimator at t_rx + d, with d the
// model's delay for it, so the network's own latency adds to the modelled
// one. Seeded per directed link, as in the replay.
//
// OnSample runs on the DDS receive thread, TakeDue on the node's loop.
#ifndef SWARMFUSE_TRANSPORT_INBOX_H_
#define SWARMFUSE_TRANSPORT_INBOX_H_

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <queue>
#include <string>
#include <vector>

#include "sim/comm_model.h"
#include "transport/codec.h"

namespace swarmfuse::transport {

struct SenderStats {
  uint64_t packets = 0;     // accepted
  uint64_t bytes = 0;       // serialized size of the accepted packets
  uint64_t seq_gaps = 0;    // packets the network lost (missing sequence numbers)
  uint64_t restarts = 0;    // the sender's sequence started again (a restarted node)
  uint64_t stage_lost = 0;  // dropped by the delay stage's loss model
  Time first_t = 0, last_t = 0;
  uint32_t last_seq = 0;
  // Receive time − stamp of each accepted packet (log seconds): the sender's
  // scheduling, DDS and the network, before the delay stage adds its own.
  std::vector<float> latency_s;
};

struct LinkStats {
  std::map<DroneId, SenderStats> senders;
  std::array<uint64_t, kRejectCount> rejected{};
  std::string last_reject;  // the detail of the latest one
  uint64_t Rejected() const;
  nlohmann::json ToJson() const;
};

struct InboxOptions {
  double max_clock_skew_s = 5.0;
  bool use_comm_model = true;
  sim::CommOptions comm;   // latency, jitter, and loss when apply_loss
  bool apply_loss = true;  // false when the network itself loses packets
  uint64_t seed = 1;
};

class Inbox {
 public:
  Inbox(DecodeContext context, InboxOptions options);

  // A sample received at time `now` (log clock). Never throws on its content.
  void OnSample(const WireBroadcast& wire, Time now);
  // Messages whose delivery time is ≤ now, in delivery order.
  std::vector<BroadcastMessage> TakeDue(Time now);
  LinkStats stats() const;

 private:
  struct Scheduled {
    Time at;
    uint64_t order;
    std::vector<BroadcastMessage> messages;
    bool operator>(const Scheduled& o) const { return at != o.at ? at > o.at : order > o.order; }
  };
  void Count(Reject why, std::string detail);
  bool CheckTime(const Packet& p, Time now);
  void Account(const Packet& p, size_t bytes, Time now);

  DecodeContext context_;
  InboxOptions options_;
  std::unique_ptr<sim::CommModel> comm_;
  mutable std::mutex mu_;
  LinkStats stats_;
  std::priority_queue<Scheduled, std::vector<Scheduled>, std::greater<Scheduled>> queue_;
  uint64_t order_ = 0;
};

}  // namespace swarmfuse::transport

#endif  // SWARMFUSE_TRANSPORT_INBOX_H_
