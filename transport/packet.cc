#include "transport/packet.h"

namespace swarmfuse::transport {

std::vector<BroadcastMessage> Packet::Messages() const {
  std::vector<BroadcastMessage> out;
  out.reserve((vio ? 1 : 0) + ranges.size() + detections.size() + heights.size());
  if (vio) out.push_back({sender, vio->t, *vio});
  for (const auto& r : ranges) out.push_back({sender, r.t, r});
  for (const auto& d : detections) out.push_back({sender, d.t, d});
  for (const auto& h : heights) out.push_back({sender, h.t, h});
  return out;
}

}  // namespace swarmfuse::transport
