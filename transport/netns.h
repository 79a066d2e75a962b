// A private network for the nodes of one swarm on one machine: each drone
// in its own network namespace, linked by a veth pair to a bridge in a hub
// namespace, so that multicast discovery and data flow as on a radio LAN.
// Loss per directed link is an nftables rule on each drone's input:
//
//   table inet swarmfuse { chain input { type filter hook input priority 0;
//     meta l4proto udp numgen random mod 10000 < N drop } }
//
// (the kernel here has no netem; nftables draws per packet and per
// receiver). Nothing leaves the namespaces, which the destructor deletes.
// Needs root and iproute2 (`ip netns`) and nftables (`nft`).
#ifndef SWARMFUSE_TRANSPORT_NETNS_H_
#define SWARMFUSE_TRANSPORT_NETNS_H_

#include <map>
#include <string>
#include <vector>

#include "core/types.h"

namespace swarmfuse::transport {

struct InterfaceCounters {
  uint64_t tx_bytes = 0, tx_packets = 0, rx_bytes = 0, rx_packets = 0;
};

class NetnsSwarm {
 public:
  // Empty when namespaces can be made here; else why not (not root, no
  // `ip netns`, no `nft`), for a clear error or a test's skip message.
  static std::string Unavailable();

  // Creates the namespaces `<prefix>h` (hub) and `<prefix>n<drone>`, and the
  // loss rules (loss in [0, 1]). Throws TransportError naming the failed
  // command (after removing whatever it had made).
  NetnsSwarm(const std::string& prefix, const std::vector<DroneId>& drones, double loss);
  ~NetnsSwarm();
  NetnsSwarm(const NetnsSwarm&) = delete;
  NetnsSwarm& operator=(const NetnsSwarm&) = delete;

  // The namespace of a drone, as named under /run/netns.
  std::string Namespace(DroneId drone) const;
  // Enters that namespace (for a forked child, before exec). Returns false
  // and sets errno on failure.
  bool Enter(DroneId drone) const noexcept;
  // The counters of the drone's interface (what it sent and received on
  // the wire: IP, UDP and RTPS headers and discovery included).
  InterfaceCounters Counters(DroneId drone) const;
  // Removes everything made (also done by the destructor).
  void Remove() noexcept;

 private:
  std::string prefix_;
  std::vector<DroneId> drones_;
  std::vector<std::string> made_;  // namespaces, to remove
  std::map<DroneId, int> fds_;     // open /run/netns/<ns>, for setns
};

}  // namespace swarmfuse::transport

#endif  // SWARMFUSE_TRANSPORT_NETNS_H_
