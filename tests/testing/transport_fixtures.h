// Packets and receivers for the transport tests.
#ifndef SWARMFUSE_TESTS_TESTING_TRANSPORT_FIXTURES_H_
#define SWARMFUSE_TESTS_TESTING_TRANSPORT_FIXTURES_H_

#include "transport/codec.h"
#include "transport/packet.h"

namespace swarmfuse::testing {

// A packet holding one VIO sample (at the origin, level) of `sender`.
inline transport::Packet VioPacket(DroneId sender, uint32_t seq, Time t) {
  transport::Packet p;
  p.sender = sender;
  p.seq = seq;
  p.t = t;
  VioSample v;
  v.t = t;
  v.drone = sender;
  p.vio = v;
  return p;
}

// Drone `self` of a swarm of drones 0, 1 and 2.
inline transport::DecodeContext ThreeDroneReceiver(DroneId self = 0) {
  transport::DecodeContext c;
  c.drones = {0, 1, 2};
  c.self = self;
  return c;
}

}  // namespace swarmfuse::testing

#endif  // SWARMFUSE_TESTS_TESTING_TRANSPORT_FIXTURES_H_
