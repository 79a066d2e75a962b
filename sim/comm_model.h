// The swarm's radio network for decentralized replays: each directed link
// loses packets and delays them. Applied by the runner at replay time, never
// baked into a log, so one log can be replayed under many networks.
#ifndef SWARMFUSE_SIM_COMM_MODEL_H_
#define SWARMFUSE_SIM_COMM_MODEL_H_

#include <cstdint>
#include <map>
#include <optional>
#include <utility>

#include "core/types.h"
#include "sim/random.h"

namespace swarmfuse::sim {

struct LinkOptions {
  double loss_rate = 0.05;  // probability a packet is dropped
  // Delay = max(0, N(latency, jitter²)); with jitter, packets can overtake
  // each other unless CommOptions::preserve_order.
  double latency_ms = 20.0;
  double jitter_ms = 5.0;
  // Network faults (docs/robustness.md), drawn from their own random stream
  // so that they leave the losses and delays above unchanged:
  // with this probability a delivered packet arrives a second time,
  // latency_ms (± jitter) after its first arrival;
  double duplicate_rate = 0.0;
  // with this probability a packet is held reorder_delay_ms longer, so that
  // later packets overtake it.
  double reorder_rate = 0.0;
  double reorder_delay_ms = 100.0;
};

struct CommOptions {
  LinkOptions link;  // every link unless overridden below
  // Overrides per directed link (from, to).
  std::map<std::pair<DroneId, DroneId>, LinkOptions> per_link;
  // Deliver each link's packets in sending order (a packet waits for the
  // one sent before it).
  bool preserve_order = false;
};

class CommModel {
 public:
  // Throws std::invalid_argument on negative or out-of-range options.
  CommModel(const CommOptions& opts, uint64_t seed);

  // When a packet sent at t_sent from `from` reaches `to`; nullopt = lost.
  // A drone's own packets (to == from) always arrive at once. Each directed
  // link draws from its own stream, so a link's results depend only on the
  // seed and the order of that link's calls.
  std::optional<Time> Arrival(DroneId from, DroneId to, Time t_sent);
  // The arrival of a second copy of a packet that first arrived at
  // `first_arrival`, or nullopt (LinkOptions::duplicate_rate).
  std::optional<Time> Duplicate(DroneId from, DroneId to, Time first_arrival);

  const LinkOptions& Link(DroneId from, DroneId to) const;

 private:
  struct LinkState {
    Rng rng;
    Rng fault_rng;  // duplicates and reordering only
    Time last_arrival;
  };
  LinkState& State(DroneId from, DroneId to);

  CommOptions opts_;
  uint64_t seed_;
  std::map<std::pair<DroneId, DroneId>, LinkState> links_;
};

}  // namespace swarmfuse::sim

#endif  // SWARMFUSE_SIM_COMM_MODEL_H_
