// Groups a drone's own measurements into the packets it broadcasts: one per
// VIO sample, carrying the ranges and detections measured since the previous
// one (at 100 Hz VIO, a measurement waits at most 10 ms). A measurement
// waits no longer than max_hold_s for a VIO sample: then it goes alone.
#ifndef SWARMFUSE_TRANSPORT_PACKETIZER_H_
#define SWARMFUSE_TRANSPORT_PACKETIZER_H_

#include <cstddef>
#include <vector>

#include "transport/codec.h"
#include "transport/packet.h"

namespace swarmfuse::transport {

struct PacketizerOptions {
  double max_hold_s = 0.02;
  // Per packet; more makes a second packet. At most the wire's limits.
  int max_ranges = kMaxRangesPerPacket;
  int max_detections = kMaxDetectionsPerPacket;
};

class Packetizer {
 public:
  // `own`: the drone's messages (sender == self), sorted by stamp.
  Packetizer(DroneId self, std::vector<BroadcastMessage> own, PacketizerOptions options = {});

  // Forgets messages stamped before t (a node that starts mid-flight never
  // measured them).
  void SkipBefore(Time t);
  // Queues a message made while running (a detection its estimator has just
  // labelled), in stamp order among those not yet sent.
  void Push(BroadcastMessage m);
  // The packets due by `now`, in order. Appends to `out`.
  void Due(Time now, std::vector<Packet>* out);
  // No message left to send.
  bool done() const { return cursor_ >= own_.size() && Empty(); }

 private:
  bool Empty() const {
    return pending_.ranges.empty() && pending_.detections.empty() && pending_.heights.empty();
  }
  void Emit(std::vector<Packet>* out);

  DroneId self_;
  std::vector<BroadcastMessage> own_;
  PacketizerOptions options_;
  size_t cursor_ = 0;
  Packet pending_;
  Time oldest_pending_ = 0.0;
  uint32_t next_seq_ = 0;
};

}  // namespace swarmfuse::transport

#endif  // SWARMFUSE_TRANSPORT_PACKETIZER_H_
