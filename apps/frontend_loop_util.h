// Shared by the frontend-in-the-loop tests: a built-in scenario simulated
// with the frontend's detections.
#ifndef SWARMFUSE_APPS_FRONTEND_LOOP_UTIL_H_
#define SWARMFUSE_APPS_FRONTEND_LOOP_UTIL_H_

#include <string>

#include "apps/frontend_detections.h"
#include "sim/scenario.h"

namespace swarmfuse::apps {

// Seed 31: not a training (101–104, 201–204, 600–699) or tuning (50–58) seed.
inline constexpr uint64_t kFrontendLoopSeed = 31;

inline SwarmLog FrontendLog(const std::string& scenario_name, FrontendSimStats* stats = nullptr) {
  sim::Scenario scenario = sim::LoadScenario(scenario_name);
  scenario.sensors.detection.source = sim::DetectionSource::kFrontend;
  return SimulateScenarioLog(scenario, kFrontendLoopSeed, {}, {}, stats);
}

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_FRONTEND_LOOP_UTIL_H_
