// A synthetic log with ground truth and a run whose estimates are the truth
// plus known errors, for the tests of eval's samples, distributions and export.
#ifndef SWARMFUSE_EVAL_TESTING_RUN_H_
#define SWARMFUSE_EVAL_TESTING_RUN_H_

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "core/swarm_log.h"
#include "eval/metrics.h"
#include "eval/replay.h"

namespace swarmfuse::eval::testing {

// Three drones on circles of different radii and rates, 20 s at 100 Hz truth.
inline SwarmLog MakeTruthLog() {
  SwarmLog log;
  log.meta.drones = {0, 1, 2};
  for (int k = 0; k <= 2000; ++k) {
    const double t = 0.01 * k;
    for (DroneId d : log.meta.drones) {
      const double w = 0.2 + 0.15 * d, r = 1.0 + d;
      GroundTruthSample g;
      g.t = t;
      g.drone = d;
      g.p = Eigen::Vector3d(r * std::cos(w * t) + 2 * d, r * std::sin(w * t), 1 + 0.1 * d);
      g.q = Eigen::Quaterniond(Eigen::AngleAxisd(w * t + d, Eigen::Vector3d::UnitZ()));
      log.groundtruth.push_back(g);
      VioSample v;
      v.t = t;
      v.drone = d;
      v.p = g.p;
      v.q = g.q;
      log.vio.push_back(v);
    }
  }
  return log;
}

// Predictions at 100 Hz and solves at 5 Hz for every pair, truth ⊞ Gaussian
// errors (σ 5 cm, 2°). Pair (k, i) initializes at 1 + k + 0.5 i s; estimates
// before that are there (and must not be scored), and estimates run to 20.5 s,
// past the truth (not scorable).
inline ReplayResult MakeRun(const SwarmLog& log, uint32_t seed = 3) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const GroundTruth gt(log);
  ReplayResult r;
  for (DroneId k : log.meta.drones) {
    for (DroneId i : log.meta.drones) {
      if (i == k) continue;
      const double init = 1.0 + k + 0.5 * i;
      r.init_events.push_back({init, k, i, false, 0.1});
      r.init_events.push_back({init + 5, k, i, true, 0.1});  // a later re-init: not the start
      for (int s = 50; s <= 2050; ++s) {
        const double t = 0.01 * s;
        const auto truth = gt.Relative(k, i, std::min(t, 20.0));
        Vector4 e(0.05 * n(rng), 0.05 * n(rng), 0.05 * n(rng), 2.0 * M_PI / 180 * n(rng));
        const Pose4 est = truth->Boxplus(e);
        r.estimates.push_back({t, k, i, est, RelativeEstimate::Kind::kPrediction});
        if (s % 20 == 0) r.estimates.push_back({t, k, i, est, RelativeEstimate::Kind::kSolve});
      }
    }
  }
  return r;
}

inline std::filesystem::path FreshDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("swarmfuse_eval_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

}  // namespace swarmfuse::eval::testing

#endif  // SWARMFUSE_EVAL_TESTING_RUN_H_
