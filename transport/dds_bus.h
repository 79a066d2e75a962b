// The swarm broadcast topic over CycloneDDS (docs/nodes.md):
//   topic  rt/swarmfuse/broadcast   (ROS 2: /swarmfuse/broadcast)
//   type   swarmfuse_msgs::msg::dds_::Broadcast_
//   QoS    best effort, volatile; writer keep-last 1, reader keep-last
//          reader_depth (a receive thread takes samples as they arrive, so
//          the depth only matters if that thread is starved).
//
// Network: kLoopback confines the domain to `lo` (multicast enabled on it),
// for one machine; kDefault leaves it to CYCLONEDDS_URI, or Cyclone's own
// choice of interface when that is unset (a vehicle, a network namespace).
#ifndef SWARMFUSE_TRANSPORT_DDS_BUS_H_
#define SWARMFUSE_TRANSPORT_DDS_BUS_H_

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "transport/codec.h"

namespace swarmfuse::transport {

class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr const char* kBroadcastTopic = "rt/swarmfuse/broadcast";

struct DdsOptions {
  int domain = 0;  // DDS domain id, 0..230 (ROS_DOMAIN_ID)
  enum class Network { kDefault, kLoopback };
  Network network = Network::kDefault;
  std::string topic = kBroadcastTopic;
  int reader_depth = 64;
  // Participant announcements (SPDP) in the configurations this class
  // writes (kLoopback, or kDefault without CYCLONEDDS_URI): a lost
  // announcement is repeated after this long, not after Cyclone's 30 s.
  double spdp_interval_s = 1.0;
  // Cyclone's discovery tag, also only in those configurations: nodes
  // with different tags ignore each other on the same domain id, so
  // parallel swarms and tests on one machine never cross-talk. Empty for
  // talking to ROS 2.
  std::string tag;
};

// Parses "loopback" or "default"; throws std::invalid_argument otherwise.
DdsOptions::Network ParseNetwork(const std::string& s);

class DdsBus {
 public:
  using SampleHandler = std::function<void(const WireBroadcast&)>;

  // Creates the domain, participant, topic and writer. Throws TransportError
  // naming the DDS call and its error.
  explicit DdsBus(const DdsOptions& options);
  ~DdsBus();
  DdsBus(const DdsBus&) = delete;
  DdsBus& operator=(const DdsBus&) = delete;

  // Publishes one sample; returns its serialized size in bytes.
  size_t Publish(const Packet& packet);
  // Publishes a sample as given (tests: a stranger's malformed sample).
  void PublishRaw(const WireBroadcast& sample);
  // Creates the reader and a thread that hands every received sample to
  // `handler` (on that thread) until the bus is destroyed.
  void StartReceiving(SampleHandler handler);
  // Readers matched to this bus's writer (others that will hear it).
  int MatchedReaders() const;
  int MatchedWriters() const;  // after StartReceiving
  // Samples on this bus's topic whose bytes did not decode (wrong size or
  // layout, from a writer without type information), since this bus was
  // made. DDS drops them before any reader; this counts its log lines about
  // them, which it would otherwise print to stderr one per sample.
  uint64_t MalformedSamples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swarmfuse::transport

#endif  // SWARMFUSE_TRANSPORT_DDS_BUS_H_
