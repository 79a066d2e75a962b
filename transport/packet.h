// One DDS sample of the swarm broadcast, as the transport sees it: a drone's
// VIO sample and the ranges, detections and heights it measured since its
// previous broadcast (transport/swarmfuse_msgs.idl). The estimators never see packets,
// only the BroadcastMessages they carry.
#ifndef SWARMFUSE_TRANSPORT_PACKET_H_
#define SWARMFUSE_TRANSPORT_PACKET_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "core/messages.h"

namespace swarmfuse::transport {

struct Packet {
  DroneId sender = 0;
  uint32_t seq = 0;  // per sender, +1 per packet, from 0 at each node start
  Time t = 0.0;      // the VIO sample's stamp, or the newest measurement's
  std::optional<VioSample> vio;
  std::vector<UwbRange> ranges;       // from == sender
  std::vector<Detection> detections;  // observer == sender
  std::vector<HeightSample> heights;  // drone == sender
  // One message per VIO sample, range, detection and height, in that order.
  std::vector<BroadcastMessage> Messages() const;
};

}  // namespace swarmfuse::transport

#endif  // SWARMFUSE_TRANSPORT_PACKET_H_
