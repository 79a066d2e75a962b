// What one drone broadcasts to the swarm. Estimators consume only these, so a
// log replay and a network transport feed them the same way.
#ifndef SWARMFUSE_CORE_MESSAGES_H_
#define SWARMFUSE_CORE_MESSAGES_H_

#include <variant>

#include "core/measurements.h"

namespace swarmfuse {

// One packet: a single VIO sample, range, detection or height from its sender. A
// drone's own sensors reach its own estimator as the same messages.
struct BroadcastMessage {
  DroneId sender = 0;
  Time t = 0.0;  // sender's stamp of the measurement
  std::variant<VioSample, UwbRange, Detection, HeightSample> payload;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_CORE_MESSAGES_H_
