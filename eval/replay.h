// The decentralized runner: replays a swarm log through one estimator per
// drone, in time order, like the real system.
//
// Every measurement becomes the BroadcastMessage its drone would send. Each
// estimator receives its own drone's messages at once and the others' when
// (and if) the link delivers them. At every tick t, an estimator first gets
// the messages that have arrived by t, then runs, then predicts at t: no
// estimate at t can use data stamped after t.
#ifndef SWARMFUSE_EVAL_REPLAY_H_
#define SWARMFUSE_EVAL_REPLAY_H_

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/relative_estimator.h"
#include "core/swarm_log.h"

namespace swarmfuse::eval {

// Arrival time at `to` of a message `from` sent at t, or nullopt if lost.
using LinkModel = std::function<std::optional<Time>(DroneId from, DroneId to, Time t)>;

struct ReplayOptions {
  double tick_hz = 100.0;        // estimator clock
  double prediction_hz = 100.0;  // real-time output rate
  int threads = 2;               // estimators run in parallel
  // Deliveries between different drones; null delivers everything at once.
  // Called once per (message, receiver) in a fixed order, so a seeded model
  // gives the same losses on every run.
  LinkModel link;
  // Optional: a second copy of a delivered message (a network that
  // duplicates), called with its first arrival; nullopt for no copy.
  LinkModel duplicate_link;
  // Optional: only these observers run (empty = all drones).
  std::vector<DroneId> observers;
  std::function<void(double)> progress;  // fraction done, from any thread
  // Each observer broadcasts its anonymous detections as its estimator
  // labelled them (RelativeEstimatorInterface::TakeOutgoingDetections),
  // sent when it labelled them, in place of the raw ones. The estimators then
  // run in lockstep, one tick for all before the next, in one thread.
  bool labelled_broadcast = false;
};

struct ReplayResult {
  std::vector<RelativeEstimate> estimates;  // solves and predictions, all observers
  std::vector<InitEvent> init_events;
  std::vector<HealthEvent> health_events;  // faults the estimators noticed
  std::vector<SolveStats> solves;
  std::vector<DetectionLabel> detection_labels;  // anonymous detections' labels
  double wall_s = 0.0;
  double log_duration_s = 0.0;
  size_t messages_sent = 0;
  size_t messages_lost = 0;
  size_t messages_duplicated = 0;
};

// The longest replay: a week within ±1e10 s (the log reader's limits are
// tighter). A longer span would step at 100 Hz for hours or overflow.
inline constexpr double kMaxReplaySpanS = 7 * 86400.0;
inline constexpr double kMaxReplayAbsTimeS = 1e10;

// An estimator thread threw: which drone, when, and what. Replay stops the
// other estimators and throws this instead of ending the process.
class ReplayError : public std::runtime_error {
 public:
  ReplayError(DroneId observer, Time t, const std::string& what);
  DroneId observer() const { return observer_; }
  Time t() const { return t_; }

 private:
  DroneId observer_;
  Time t_;
};

using EstimatorFactory = std::function<std::unique_ptr<RelativeEstimatorInterface>(DroneId self)>;

// The messages a log's drones broadcast, sorted by stamp.
std::vector<BroadcastMessage> BroadcastsOf(const SwarmLog& log);

// Throws ReplayError when an estimator throws, std::invalid_argument for a
// log beyond the replay limits.
ReplayResult Replay(const SwarmLog& log, const EstimatorFactory& make,
                    const ReplayOptions& options);

}  // namespace swarmfuse::eval

#endif  // SWARMFUSE_EVAL_REPLAY_H_
