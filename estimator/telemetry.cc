#include "estimator/telemetry.h"

namespace swarmfuse {

void Telemetry::RecordSolve(const SolveReport& r, const Window& window) {
  SolveStats s;
  s.t = window.empty() ? 0.0 : window.back().t;
  s.observer = self_;
  s.solve_ms = r.total_ms;
  s.iterations = r.iterations;
  s.residuals = r.residual_blocks;
  s.variables = r.variables;
  s.keyframes = static_cast<int>(window.size());
  // What the same window would hold without pruning, for the same drones.
  int unpruned_res = 0, unpruned_vars = 0;
  for (const auto& kf : window) {
    unpruned_res += kf.unpruned.residuals;
    unpruned_vars += kf.unpruned.variables;
  }
  s.residuals_before_pruning = pruning_ ? unpruned_res : s.residuals;
  s.variables_before_pruning = pruning_ ? unpruned_vars : s.variables;
  solve_stats_.push_back(s);
}

void Telemetry::RecordInit(Time t, DroneId target, bool reinit, double normalized_cost) {
  init_events_.push_back(InitEvent{t, self_, target, reinit, normalized_cost});
}

void Telemetry::RecordHealth(HealthEvent event) {
  event.observer = self_;
  health_events_.push_back(std::move(event));
}

std::vector<InitEvent> Telemetry::TakeInitEvents() {
  std::vector<InitEvent> out;
  out.swap(init_events_);
  return out;
}

std::vector<SolveStats> Telemetry::TakeSolveStats() {
  std::vector<SolveStats> out;
  out.swap(solve_stats_);
  return out;
}

}  // namespace swarmfuse
