// The clock a node runs on: log time advancing with the wall clock, `rate`
// times faster. Every node of a swarm is given the same wall-clock start
// (seconds since the Unix epoch), so they share one log clock; a node that
// starts late (a restart) joins it mid-flight.
#ifndef SWARMFUSE_TRANSPORT_LOG_CLOCK_H_
#define SWARMFUSE_TRANSPORT_LOG_CLOCK_H_

#include <chrono>

#include "core/types.h"

namespace swarmfuse::transport {

// Seconds since the Unix epoch.
inline double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

class LogClock {
 public:
  // Log time `log_start` is wall time `wall_start`.
  LogClock(double wall_start, Time log_start, double rate)
      : wall_start_(wall_start), log_start_(log_start), rate_(rate) {}
  Time Now() const { return At(WallNow()); }
  Time At(double wall) const { return log_start_ + rate_ * (wall - wall_start_); }
  double WallAt(Time t) const { return wall_start_ + (t - log_start_) / rate_; }
  double rate() const { return rate_; }

 private:
  double wall_start_;
  Time log_start_;
  double rate_;
};

}  // namespace swarmfuse::transport

#endif  // SWARMFUSE_TRANSPORT_LOG_CLOCK_H_
