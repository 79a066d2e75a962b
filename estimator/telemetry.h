// Telemetry: the one way experiment counters leave an estimator.
//
// Solve statistics (timing, iterations, the window's size with and without
// hover pruning), (re-)initialization events and health events are recorded here by the
// orchestrator and drained through RelativeEstimatorInterface's
// TakeSolveStats / TakeInitEvents / TakeHealthEvents.
#ifndef SWARMFUSE_ESTIMATOR_TELEMETRY_H_
#define SWARMFUSE_ESTIMATOR_TELEMETRY_H_

#include <utility>
#include <vector>

#include "core/relative_estimator.h"
#include "estimator/window.h"
#include "graph/sliding_window_graph.h"

namespace swarmfuse {

class Telemetry {
 public:
  // With `pruning` off the counts before pruning are the counts.
  Telemetry(DroneId self, bool pruning) : self_(self), pruning_(pruning) {}

  void RecordSolve(const SolveReport& report, const Window& window);
  void RecordInit(Time t, DroneId target, bool reinit, double normalized_cost);
  // A fault noticed (its observer is set to drone k).
  void RecordHealth(HealthEvent event);

  std::vector<InitEvent> TakeInitEvents();
  std::vector<SolveStats> TakeSolveStats();
  std::vector<HealthEvent> TakeHealthEvents() { return std::exchange(health_events_, {}); }

 private:
  DroneId self_;
  bool pruning_;
  std::vector<InitEvent> init_events_;
  std::vector<SolveStats> solve_stats_;
  std::vector<HealthEvent> health_events_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_TELEMETRY_H_
