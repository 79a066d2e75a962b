// Telemetry: the one way experiment counters leave an estimator.
//
// Solve statistics (timing, iterations, the window's size with and without
// hover pruning) and (re-)initialization events are recorded here by the
// orchestrator and drained through RelativeEstimatorInterface's
// TakeSolveStats / TakeInitEvents.
#ifndef SWARMFUSE_ESTIMATOR_TELEMETRY_H_
#define SWARMFUSE_ESTIMATOR_TELEMETRY_H_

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

  std::vector<InitEvent> TakeInitEvents();
  std::vector<SolveStats> TakeSolveStats();

 private:
  DroneId self_;
  bool pruning_;
  std::vector<InitEvent> init_events_;
  std::vector<SolveStats> solve_stats_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_TELEMETRY_H_
