#include "benchmarks/window_fixture.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <vector>

#include "estimator/vio_buffer.h"
#include "eval/replay.h"
#include "sim/simulator.h"

namespace swarmfuse::bench {
namespace {

sim::Waypoint Corner(const Eigen::Vector3d& p, double hover_s) { return {p, hover_s, 0.0}; }

}  // namespace

sim::Scenario BenchScenario(int n) {
  if (n < 2) throw std::invalid_argument("BenchScenario: needs at least 2 drones");
  sim::Scenario s;
  s.name = "bench_" + std::to_string(n) + "_drones";
  s.seed = kSeed;
  s.limits = {1.0, 1.0};
  s.final_hover_s = 2.0;
  // Keeps the paper's small-yaw initialization valid (see the header).
  s.sensors.vio.random_yaw = false;
  // The paper configuration has no robust losses or gates: with outliers its
  // health check keeps dropping drones and its window never holds them all.
  s.sensors.uwb.outlier_rate = 0.0;
  s.sensors.detection.false_positive_rate = 0.0;
  const double spacing = 3.0;  // between neighbouring homes
  const double ring = n == 2 ? spacing / 2.0 : spacing / (2.0 * std::sin(M_PI / n));
  const double half = 0.7;  // half side of a lap: ≥ 1.6 m between any two drones
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    const Eigen::Vector3d home(ring * std::cos(a), ring * std::sin(a), 1.2 + 0.3 * (i % 3));
    const Eigen::Matrix3d R = YawRotation(a);
    std::array<Eigen::Vector3d, 4> c;
    const double sx[4] = {1, -1, -1, 1}, sy[4] = {1, 1, -1, -1};
    for (int k = 0; k < 4; ++k) c[k] = home + R * Eigen::Vector3d(half * sx[k], half * sy[k], 0);
    sim::DronePlan d;
    d.id = i;
    d.start = c[0];
    d.start_hover_s = 2.0 + 0.5 * i;  // staggered, so drones stop at different times
    const bool hoverer = i != 0 && i % 2 == 0;
    const int laps = hoverer ? 5 : 16;  // both ≈ 170 s
    for (int lap = 0; lap < laps; ++lap) {
      for (int k = 1; k <= 4; ++k) {
        const Eigen::Vector3d& p = c[k % 4];
        if (hoverer) {
          d.waypoints.push_back(Corner(p, 6.0));
        } else {
          // A short stop once per lap keeps each min-snap leg small.
          d.waypoints.push_back(Corner(p, k == 4 ? 1.0 : 0.0));
        }
      }
    }
    s.drones.push_back(d);
  }
  return s;
}

const SwarmLog& BenchLog(int n) { return WindowLog("bench", n); }

const SwarmLog& WindowLog(const std::string& scenario, int n) {
  static std::mutex mu;
  static std::map<std::string, std::unique_ptr<SwarmLog>> cache;
  const bool bench = scenario == "bench";
  std::lock_guard<std::mutex> lock(mu);
  auto& slot = cache[bench ? "bench/" + std::to_string(n) : scenario];
  if (!slot) {
    slot = std::make_unique<SwarmLog>(bench ? sim::Simulate(BenchScenario(n), kSeed)
                                            : sim::SimulateScenario(scenario, kSeed));
  }
  return *slot;
}

void Window::Restore(const std::map<VariableKey, Pose4>& values) {
  estimator->SetFreeValues(values);
}

namespace {

// Keeps the window's warm and cold starts and the stats of its last solve.
// `before`: the values before that solve; `alignments`: each drone's then.
void Capture(const std::map<KeyframeId, Time>& keyframe_t,
             const std::map<VariableKey, Pose4>& before, const std::map<DroneId, Pose4>& alignments,
             const std::function<Pose4(DroneId, Time)>& vio_at, const SolveStats& last, Window* w) {
  const SlidingWindowGraph& g = w->estimator->graph();
  for (const auto& key : g.Variables()) {
    const Time t = keyframe_t.at(key.keyframe);
    if (g.IsConstant(key)) {
      // Drone 0's own poses are its VIO: checks our keyframe times.
      if (key.drone == 0 && !g.Value(key).IsApprox(vio_at(0, t), 1e-6)) {
        throw std::logic_error("FillWindow: keyframe time reconstruction is off");
      }
      continue;
    }
    const Pose4 predicted = alignments.at(key.drone) * vio_at(key.drone, t);
    w->cold[key] = predicted;
    auto it = before.find(key);
    w->warm[key] = it != before.end() ? it->second : predicted;
  }
  w->log_time_s = last.t;
  w->variables_before_pruning = last.variables_before_pruning;
  w->residuals_before_pruning = last.residuals_before_pruning;
  w->iterations = last.iterations;
}

}  // namespace

std::unique_ptr<Window> FillWindow(const SwarmLog& log, EstimatorOptions options, int keyframes) {
  options.self = 0;
  options.keyframes.window_size = keyframes;
  options.solver.num_threads = 2;  // the benchmark's run condition
  ApplyLogMeta(log.meta, &options);
  auto w = std::make_unique<Window>();
  w->estimator = std::make_unique<SwarmEstimator>(options);
  SwarmEstimator& est = *w->estimator;

  // Our own copy of every drone's VIO, interpolated exactly as the estimator
  // does, to recompute the alignment-predicted value of any variable.
  std::map<DroneId, VioBuffer> vio;
  for (const auto& s : log.vio) vio[s.drone].Insert(s);
  auto vio_at = [&](DroneId d, Time t) {
    auto s = vio.at(d).At(t, options.frames.max_vio_gap_s, options.frames.max_vio_extrapolation_s);
    if (!s) throw std::runtime_error("FillWindow: no VIO of drone " + std::to_string(d));
    return ToPose4(*s);
  };
  auto all_initialized = [&]() {
    for (DroneId d : log.meta.drones) {
      if (!est.IsInitialized(d)) return false;
    }
    return true;
  };

  const std::vector<BroadcastMessage> msgs = eval::BroadcastsOf(log);
  if (msgs.empty()) throw std::runtime_error("FillWindow: empty log");
  const double dt = 1.0 / options.frames.rate_hz;
  const int64_t first = static_cast<int64_t>(std::ceil(msgs.front().t / dt));
  const int64_t last = static_cast<int64_t>(std::floor(msgs.back().t / dt));
  std::map<KeyframeId, Time> keyframe_t;
  // SWARMFUSE_BENCH_VERBOSE=1 traces the fill once per log second.
  const bool verbose = std::getenv("SWARMFUSE_BENCH_VERBOSE") != nullptr;
  size_t cursor = 0;
  std::vector<RelativeEstimate> solves;
  for (int64_t k = first; k <= last; ++k) {
    const Time now = k * dt;
    while (cursor < msgs.size() && msgs[cursor].t <= now + 1e-9) est.OnMessage(msgs[cursor++]);
    // Only the solve after which the window is full can end the fill; the
    // state it starts from is the one before this Advance plus new variables.
    std::optional<std::map<VariableKey, Pose4>> before;
    std::map<DroneId, Pose4> alignments;
    if (all_initialized() && static_cast<int>(est.NumKeyframes()) >= keyframes - 1) {
      before.emplace();
      const SlidingWindowGraph& g = est.graph();
      for (const auto& key : g.Variables()) (*before)[key] = g.Value(key);
      for (DroneId d : log.meta.drones) alignments[d] = *est.Alignment(d);
    }
    const KeyframeId newest = est.NewestKeyframeId();
    solves.clear();
    est.Advance(now, &solves);
    if (est.NewestKeyframeId() != newest) {
      if (est.NewestKeyframeId() != newest + 1) {
        throw std::logic_error("FillWindow: more than one keyframe in one tick");
      }
      // One frame per tick on this grid: the one frame_delay_s ago.
      keyframe_t[est.NewestKeyframeId()] =
          static_cast<double>(k - std::llround(options.frames.delay_s / dt)) * dt;
    }
    const std::vector<SolveStats> stats = est.TakeSolveStats();
    if (verbose && k % 100 == 0) {
      int ready = 0;
      for (DroneId d : log.meta.drones) ready += est.IsInitialized(d);
      std::fprintf(stderr, "fill t=%.0f keyframes=%zu initialized=%d/%zu variables=%zu\n", now,
                   est.NumKeyframes(), ready, log.meta.drones.size(), est.graph().NumVariables());
    }
    if (!before || stats.empty() || static_cast<int>(est.NumKeyframes()) != keyframes ||
        !all_initialized()) {
      continue;
    }

    Capture(keyframe_t, *before, alignments, vio_at, stats.back(), w.get());
    return w;
  }
  throw std::runtime_error("FillWindow: the log ended before the window held " +
                           std::to_string(keyframes) + " keyframes with every drone initialized");
}

Window& CachedWindow(const std::string& key, int n, const EstimatorOptions& options, int keyframes,
                     const std::string& scenario) {
  static std::map<std::string, std::unique_ptr<Window>> cache;
  const std::string k =
      scenario + "/" + key + "/n" + std::to_string(n) + "/m" + std::to_string(keyframes);
  auto& slot = cache[k];
  if (!slot) slot = FillWindow(WindowLog(scenario, n), options, keyframes);
  return *slot;
}

}  // namespace swarmfuse::bench
