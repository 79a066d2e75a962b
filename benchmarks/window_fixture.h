// Full sliding windows for the solve benchmarks, filled from simulated logs.
//
// A window is filled by replaying a simulated log into one SwarmEstimator
// (drone 0's view, every broadcast delivered at once) until it holds m
// keyframes with every drone initialized. The variable values just before
// that last solve are kept (the warm start: what the estimator itself starts
// from), together with the alignment-predicted values of every free variable
// (the cold start: the window re-predicted from the alignments, its own
// refinement forgotten). A benchmark restores one of them before each solve.
#ifndef SWARMFUSE_BENCHMARKS_WINDOW_FIXTURE_H_
#define SWARMFUSE_BENCHMARKS_WINDOW_FIXTURE_H_

#include <map>
#include <memory>
#include <string>

#include "core/keys.h"
#include "core/pose4.h"
#include "core/swarm_log.h"
#include "estimator/swarm_estimator.h"
#include "sim/scenario.h"

namespace swarmfuse::bench {

// Fixed seed of every simulated benchmark log.
inline constexpr uint64_t kSeed = 42;

// The benchmark flight of n ≥ 2 drones: homes 3 m apart on a ring, each
// drone flying small square laps around its home, facing the others. Drone 0
// and the odd drones keep moving; the other even drones stop 6 s at every
// corner, so about half the swarm hovers at any time and hover pruning has
// something to prune. VIO frames keep the true yaw (random_yaw off) so the
// paper's small-yaw initialization works, and there are no UWB outliers or
// false-positive detections: without robust losses or gates the paper
// configuration's health check keeps dropping drones on outliers and its
// window never holds them all. Solve time, not accuracy, is measured here.
sim::Scenario BenchScenario(int n);

// The simulated log of BenchScenario(n) with kSeed, simulated once per n.
const SwarmLog& BenchLog(int n);

// The log of a window: "bench" (BenchLog(n)) or a built-in scenario's name
// (sim::SimulateScenario with kSeed; n is then the scenario's own), once each.
const SwarmLog& WindowLog(const std::string& scenario, int n);

struct Window {
  std::unique_ptr<SwarmEstimator> estimator;
  std::map<VariableKey, Pose4> warm;  // free variables before the last solve
  std::map<VariableKey, Pose4> cold;  // free variables, alignment-predicted
  double log_time_s = 0.0;            // log time of the last solve
  // From the estimator's stats of the last solve.
  int variables_before_pruning = 0;
  int residuals_before_pruning = 0;
  int iterations = 0;  // of that last solve, as the estimator ran it

  // Sets every free variable to `values`.
  void Restore(const std::map<VariableKey, Pose4>& values);
};

// Replays `log` into an estimator for drone 0 built from `options` (its
// window size set to `keyframes`, the log's meta applied) until the window
// is full. Throws std::runtime_error when the log ends first.
std::unique_ptr<Window> FillWindow(const SwarmLog& log, EstimatorOptions options, int keyframes);

// FillWindow of WindowLog(scenario, n), cached under `key` (a name of the
// options): benchmarks of the same window share one fill.
Window& CachedWindow(const std::string& key, int n, const EstimatorOptions& options, int keyframes,
                     const std::string& scenario = "bench");

}  // namespace swarmfuse::bench

#endif  // SWARMFUSE_BENCHMARKS_WINDOW_FIXTURE_H_
