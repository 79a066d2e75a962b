#include "estimator/health_monitor.h"

namespace swarmfuse {

HealthMonitor::HealthMonitor(HealthOptions options, InitSensors sensors)
    : options_(options), sensors_(sensors) {}

std::vector<DroneId> HealthMonitor::LostDrones(const Window& window,
                                               const SlidingWindowGraph& graph,
                                               const DroneStates& drones) const {
  std::vector<DroneId> lost;
  if (options_.lost_gated_fraction <= 0) return lost;
  auto ready = [&](DroneId a, DroneId b) {
    return drones.IsInitialized(a) && drones.IsInitialized(b);
  };
  auto in_graph = [&](MeasurementId id) { return graph.FactorOf(id).has_value(); };
  for (const auto& [d, st] : drones.all()) {
    if (!st.initialized) continue;
    int used = 0, gated = 0;
    for (const auto& kf : window) {
      if (sensors_.ranges) {
        for (const auto& m : kf.ranges) {
          if ((m.i != d && m.j != d) || !ready(m.i, m.j)) continue;
          used += in_graph(m.id);
          gated += kf.refused.count(m.id);
        }
      }
      if (sensors_.detections) {
        for (const auto& m : kf.detections) {
          if ((m.observer != d && m.target != d) || !ready(m.observer, m.target)) continue;
          const bool in = in_graph(m.id);
          used += in;
          gated += !in;  // refused by the detection gate
        }
      }
    }
    if (gated >= options_.lost_min_gated &&
        gated >= options_.lost_gated_fraction * (used + gated)) {
      lost.push_back(d);
    }
  }
  return lost;
}

bool HealthMonitor::Diverged(DroneId d, std::pair<double, int> raw_errors) {
  const auto [sum, n] = raw_errors;
  int& bad = bad_solves_[d];
  if (n >= kMinHealthResiduals && sum / n > options_.reinit_normalized_cost) {
    return ++bad >= options_.reinit_solves;
  }
  bad = 0;
  return false;
}

}  // namespace swarmfuse
