// End to end: the simulator, SwarmEstimator through the decentralized
// runner (eval::Replay) and eval::Evaluate. The first 30 s of the built-in
// three_drone and two_drone_aggressive scenarios: accuracy with the defaults,
// a drone whose data stops, logs without detections or UWB, and anonymous
// detections against identified ones.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "estimator/swarm_estimator.h"
#include "eval/metrics.h"
#include "eval/replay.h"
#include "eval/samples.h"
#include "sim/comm_model.h"
#include "sim/faults.h"
#include "sim/simulator.h"

namespace swarmfuse {
namespace {
// ---------------------------------------------------------------------------
// Simulated flights through the decentralized runner: the first 30 s of the
// built-in three_drone and two_drone_aggressive scenarios (seed 3).

SwarmLog Slice(SwarmLog log, Time t_end) {
  auto keep = [t_end](auto& v) {
    v.erase(std::remove_if(v.begin(), v.end(), [t_end](const auto& m) { return m.t > t_end; }),
            v.end());
  };
  keep(log.groundtruth);
  keep(log.vio);
  keep(log.uwb);
  keep(log.detections);
  return log;
}

constexpr double kSliceS = 30.0;
constexpr uint64_t kSeed = 3;

SwarmLog Simulated(const std::string& scenario, bool anonymous = false) {
  sim::Scenario s = sim::BuiltinScenario(scenario);
  s.sensors.detection.anonymous = anonymous;
  return Slice(sim::Simulate(s, kSeed), kSliceS);
}

struct SimRun {
  eval::ReplayResult result;
  eval::EvalReport report;
};

// What `swarmfuse run` does with the "proposed" preset: default options plus
// the log's calibration, one estimator per drone, the default lossy, jittery
// link (apps::RunMethod, without depending on apps/).
SimRun RunProposed(const SwarmLog& log, bool covariance = false, double compute_slowdown = 0) {
  EstimatorOptions base;
  ApplyLogMeta(log.meta, &base);
  base.output_covariance = covariance;
  base.compute_slowdown = compute_slowdown;
  auto comm = std::make_shared<sim::CommModel>(sim::CommOptions{}, 1);
  eval::ReplayOptions ro;
  ro.threads = 2;
  ro.link = [comm](DroneId from, DroneId to, Time t) { return comm->Arrival(from, to, t); };
  SimRun r;
  r.result = eval::Replay(
      log,
      [base](DroneId self) {
        EstimatorOptions o = base;
        o.self = self;
        return std::make_unique<SwarmEstimator>(o);
      },
      ro);
  r.report = eval::Evaluate(log, r.result);
  return r;
}

const SwarmLog& ThreeDroneLog() {
  static const SwarmLog log = Simulated("three_drone");
  return log;
}
const SimRun& ThreeDroneProposed() {
  static const SimRun run = RunProposed(ThreeDroneLog());
  return run;
}
const SwarmLog& TwoDroneLog() {
  static const SwarmLog log = Simulated("two_drone_aggressive");
  return log;
}
const SimRun& TwoDroneProposed() {
  static const SimRun run = RunProposed(TwoDroneLog());
  return run;
}

const eval::PairReport* FindPair(const eval::EvalReport& r, DroneId k, DroneId i) {
  for (const auto& p : r.pairs) {
    if (p.observer == k && p.target == i) return &p;
  }
  return nullptr;
}

// Real-time position RMSE of every pair over [from, to].
double RealtimeRmse(const SwarmLog& log, const eval::ReplayResult& r, Time from, Time to) {
  const eval::GroundTruth gt(log);
  eval::ErrorAccumulator acc;
  for (const auto& e : r.estimates) {
    if (e.kind != RelativeEstimate::Kind::kPrediction || e.t < from || e.t > to) continue;
    if (auto truth = gt.Relative(e.observer, e.target, e.t)) acc.Add(e.pose, *truth);
  }
  return acc.Finish().rmse_pos_m;
}

void PrintReport(const char* what, const eval::EvalReport& r) {
  std::printf(
      "[%s] realtime RMSE pos %.4f m yaw %.3f deg (n=%zu), solve RMSE pos %.4f m, "
      "init %.2f s, uninitialized pairs %d\n",
      what, r.realtime.rmse_pos_m, r.realtime.rmse_yaw_deg, r.realtime.n, r.solve.rmse_pos_m,
      r.init_time_s, r.uninitialized_pairs);
  for (const auto& p : r.pairs) {
    std::printf("    %d→%d: RMSE %.4f m %.3f°, n=%zu, init %.2f s\n", p.observer, p.target,
                p.realtime.rmse_pos_m, p.realtime.rmse_yaw_deg, p.realtime.n, p.init_time_s);
  }
}

// Each pair has real-time output for (nearly) all of the time after its
// initialization: a pair that is lost (e.g. re-initialized over and over)
// fails this even if its few estimates are accurate.
void ExpectFullCoverage(const eval::EvalReport& r, double duration_s) {
  for (const auto& p : r.pairs) {
    SCOPED_TRACE(std::to_string(p.observer) + "→" + std::to_string(p.target));
    ASSERT_GE(p.init_time_s, 0.0);
    EXPECT_GE(double(p.realtime.n), 0.9 * (duration_s - p.init_time_s) * 100.0);
  }
}

// Measured with this seed and slice: three_drone 0.036 m / 0.42° (solves
// 0.035 m), every pair ≤ 0.041 m, all initialized at 1.0 s;
// two_drone_aggressive 0.030 m / 0.54°, initialized at 1.0 s. Bounds ≈ 2×.
TEST(EndToEndTest, ThreeDroneAccuracyWithDefaults) {
  const SimRun& run = ThreeDroneProposed();
  PrintReport("three_drone proposed", run.report);
  EXPECT_EQ(run.report.uninitialized_pairs, 0);
  EXPECT_LT(run.report.init_time_s, 3.0);
  EXPECT_LT(run.report.realtime.rmse_pos_m, 0.07);
  EXPECT_LT(run.report.solve.rmse_pos_m, 0.07);
  EXPECT_LT(run.report.realtime.rmse_yaw_deg, 1.0);
  for (const auto& p : run.report.pairs) {
    EXPECT_LT(p.realtime.rmse_pos_m, 0.08) << p.observer << "→" << p.target;
  }
  ExpectFullCoverage(run.report, kSliceS);
}

TEST(EndToEndTest, TwoDroneAggressiveAccuracyWithDefaults) {
  const SimRun& run = TwoDroneProposed();
  PrintReport("two_drone_aggressive proposed", run.report);
  EXPECT_EQ(run.report.uninitialized_pairs, 0);
  EXPECT_LT(run.report.init_time_s, 3.0);
  EXPECT_LT(run.report.realtime.rmse_pos_m, 0.06);
  EXPECT_LT(run.report.realtime.rmse_yaw_deg, 1.2);
  ExpectFullCoverage(run.report, kSliceS);
}

TEST(EndToEndTest, DroneWhoseDataStopsMidFlight) {
  const double cut = 18.0;
  SwarmLog log = ThreeDroneLog();
  auto drop = [&](auto& v, auto involves) {
    v.erase(
        std::remove_if(v.begin(), v.end(), [&](const auto& m) { return m.t > cut && involves(m); }),
        v.end());
  };
  drop(log.vio, [](const VioSample& s) { return s.drone == 2; });
  drop(log.uwb, [](const UwbRange& r) { return r.from == 2 || r.to == 2; });
  drop(log.detections, [](const Detection& d) { return d.observer == 2 || d.target == 2; });
  const SimRun run = RunProposed(log);
  PrintReport("three_drone, drone 2 silent after 18 s", run.report);
  // Drones 0 and 1 keep estimating each other to the end, as well as with
  // drone 2 present.
  for (auto [k, i] : {std::pair<DroneId, DroneId>{0, 1}, {1, 0}}) {
    SCOPED_TRACE(std::to_string(k) + "→" + std::to_string(i));
    const auto* p = FindPair(run.report, k, i);
    ASSERT_NE(p, nullptr);
    ASSERT_GE(p->init_time_s, 0.0);
    EXPECT_GE(double(p->realtime.n), 0.9 * (kSliceS - p->init_time_s) * 100.0);
    EXPECT_LT(p->realtime.rmse_pos_m, 0.08);  // measured 0.036 / 0.041 m
    const auto* full = FindPair(ThreeDroneProposed().report, k, i);
    ASSERT_NE(full, nullptr);
    EXPECT_LT(p->realtime.rmse_pos_m, 1.5 * full->realtime.rmse_pos_m + 0.02);
    Time last = -1;
    for (const auto& e : run.result.estimates) {
      if (e.observer == k && e.target == i) last = std::max(last, e.t);
    }
    EXPECT_GT(last, kSliceS - 0.5);
  }
  // Nobody keeps predicting drone 2 long after its VIO stopped, and what was
  // said about it before is still sane.
  for (const auto& e : run.result.estimates) {
    if (e.target == 2 && e.kind == RelativeEstimate::Kind::kPrediction) {
      EXPECT_LT(e.t, cut + 0.5);
    }
  }
  EXPECT_LT(RealtimeRmse(log, run.result, 0.0, kSliceS), 0.08);  // measured 0.036 m
  // And drones 0 and 1 say so, once each, a second after drone 2's last VIO.
  for (DroneId k : {0, 1}) {
    int silent = 0;
    for (const auto& e : run.result.health_events) {
      if (e.observer != k || e.kind != "silent") continue;
      ++silent;
      EXPECT_EQ(e.drone, 2);
      EXPECT_NEAR(e.t, cut + 1.0, 0.2);
      EXPECT_NEAR(e.value, cut, 0.05);
    }
    EXPECT_EQ(silent, 1) << "observer " << k;
  }
}

TEST(EndToEndTest, CleanFlightRaisesNoHealthEvent) {
  for (const auto& e : ThreeDroneProposed().result.health_events) {
    ADD_FAILURE() << "observer " << e.observer << ": " << e.message;
  }
  for (const auto& e : TwoDroneProposed().result.health_events) {
    ADD_FAILURE() << "observer " << e.observer << ": " << e.message;
  }
}

// Drone 1's VIO jumps 3 m (or resets) at 15 s: every drone (drone 1 itself
// too) finds the jump and re-aligns drone 1 after it, and the error is back
// within a second, not after the window has forgotten the jump.
void ExpectVioJumpRepaired(double jump_m, bool reset) {
  sim::FaultOptions f;
  f.vio_drone = 1;
  f.vio_jump_m = jump_m;
  f.vio_reset = reset;
  f.fault_at_s = 15.0;
  const SwarmLog log = sim::ApplyFaults(ThreeDroneLog(), f, kSeed);
  const SimRun run = RunProposed(log);
  std::set<DroneId> found;
  for (const auto& e : run.result.health_events) {
    EXPECT_EQ(e.kind, "vio_jump") << e.message;
    EXPECT_EQ(e.drone, 1);
    EXPECT_NEAR(e.t, 15.0, 0.5);
    found.insert(e.observer);
  }
  EXPECT_EQ(found, (std::set<DroneId>{0, 1, 2}));
  const double after = RealtimeRmse(log, run.result, 16.0, kSliceS);
  std::printf("VIO %s: RMSE over [16, 30] s %.4f m\n", reset ? "reset" : "jump", after);
  EXPECT_LT(after, 0.08);  // clean: 0.036 m over the whole slice
}

// murp_height_change (docs/simulator.md): three drones in horizontal planes
// with 1 Hz ranges, on a side of the z mirror by chance until drone 3 climbs
// at 57 s. Whatever side each pair lands on, no estimate left unflagged is
// off by a mirror (2.5 m here): every one within 1 m in z. (`swarmfuse run`
// on seeds 2 and 5: 3 flips each after the climb; unflagged z RMSE 0.138
// and 0.164 m, none off by 1 m; flagged 1.98 and 2.01 m.)
TEST(EndToEndTest, HeightChangeLeavesNoWrongSideUnflagged) {
  for (uint64_t seed : {2, 5}) {
    const SwarmLog log = sim::Simulate(
        sim::LoadScenarioFile(SWARMFUSE_SCENARIO_DIR "/murp_height_change.yaml"), seed);
    const SimRun run = RunProposed(log);
    int flips = 0;
    for (const auto& e : run.result.health_events) flips += e.kind == "z_mirror_flip";
    eval::ReplayResult unflagged = run.result;
    auto& v = unflagged.estimates;
    v.erase(std::remove_if(v.begin(), v.end(), [](const auto& e) { return e.z_ambiguous; }),
            v.end());
    size_t n = 0;
    double worst = 0;
    for (const auto& sample : eval::ScoredSamples(log, unflagged)) {
      worst = std::max(worst, std::abs(eval::SampleError(sample)[2]));
      ++n;
    }
    std::printf(
        "height change, seed %d: %d flip(s), %zu unflagged samples, worst z error %.3f m, "
        "all-sample z RMSE %.3f m\n",
        static_cast<int>(seed), flips, n, worst, run.report.realtime.rmse_z_m);
    EXPECT_GT(n, 0u) << seed;
    EXPECT_LT(worst, 1.0) << seed;
  }
}

TEST(EndToEndTest, VioJumpIsFoundAndRepaired) { ExpectVioJumpRepaired(3.0, false); }
TEST(EndToEndTest, VioResetIsFoundAndRepaired) { ExpectVioJumpRepaired(0.0, true); }

TEST(EndToEndTest, LogWithoutDetections) {
  // UWB alone needs rich motion to initialize: two_drone_aggressive's loops
  // give it (measured: at 13.4 / 16.4 s, RMSE 0.17 m). three_drone's slow
  // vertex-to-vertex moves leave the yaw ambiguous for its first 30 s.
  SwarmLog log = TwoDroneLog();
  log.detections.clear();
  const SimRun run = RunProposed(log);
  PrintReport("two_drone_aggressive, no detections", run.report);
  EXPECT_EQ(run.report.uninitialized_pairs, 0);
  EXPECT_LT(run.report.init_time_s, 25.0);
  EXPECT_TRUE(std::isfinite(run.report.realtime.rmse_pos_m));
  EXPECT_GT(run.report.realtime.n, 1000u);
  EXPECT_LT(run.report.realtime.rmse_pos_m, 0.35);
}

TEST(EndToEndTest, LogWithoutUwb) {
  SwarmLog log = ThreeDroneLog();
  log.uwb.clear();
  log.meta.range_calibration.clear();
  const SimRun run = RunProposed(log);
  PrintReport("three_drone, no UWB", run.report);
  // Detections alone initialize every pair (measured: at 1.0 s, 0.035 m).
  EXPECT_EQ(run.report.uninitialized_pairs, 0);
  EXPECT_LT(run.report.init_time_s, 3.0);
  EXPECT_TRUE(std::isfinite(run.report.realtime.rmse_pos_m));
  EXPECT_LT(run.report.realtime.rmse_pos_m, 0.07);
  ExpectFullCoverage(run.report, kSliceS);
}

TEST(EndToEndTest, AnonymousDetectionsStayCloseToIdentified) {
  const SwarmLog log = Simulated("two_drone_aggressive", /*anonymous=*/true);
  size_t anonymous = 0;
  for (const auto& d : log.detections) anonymous += d.target == kAnonymousDrone;
  ASSERT_EQ(anonymous, log.detections.size());
  ASSERT_GT(anonymous, 100u);
  const SimRun run = RunProposed(log);
  PrintReport("two_drone_aggressive, anonymous detections", run.report);
  // Anonymous detections wait for a UWB initialization; once matched they
  // bring the accuracy back to that of identified ones. Compare the last 8 s.
  EXPECT_EQ(run.report.uninitialized_pairs, 0);
  const double anon = RealtimeRmse(log, run.result, kSliceS - 8.0, kSliceS);
  const double id = RealtimeRmse(TwoDroneLog(), TwoDroneProposed().result, kSliceS - 8.0, kSliceS);
  // Measured: 0.029 m both.
  std::printf("last 8 s: anonymous %.4f m, identified %.4f m\n", anon, id);
  EXPECT_LT(anon, 1.5 * id + 0.02);
  EXPECT_LT(anon, 0.06);
}

// With estimator.output_covariance every solve output of an initialized
// pair carries a symmetric positive-definite covariance, and the estimates
// themselves do not change (the covariance only reads the solved window).
TEST(EndToEndTest, CovariancesOnRequestLeaveTheEstimatesAlone) {
  const SwarmLog log = ThreeDroneLog();
  const SimRun run = RunProposed(log, /*covariance=*/true);
  const SimRun plain = RunProposed(log, /*covariance=*/false);
  ASSERT_EQ(run.result.estimates.size(), plain.result.estimates.size());
  size_t solves = 0, with = 0;
  for (size_t i = 0; i < run.result.estimates.size(); ++i) {
    const RelativeEstimate& e = run.result.estimates[i];
    ASSERT_TRUE(e.pose.IsApprox(plain.result.estimates[i].pose, 0.0)) << "estimate " << i;
    if (e.kind != RelativeEstimate::Kind::kSolve) {
      EXPECT_FALSE(e.covariance.has_value());
      continue;
    }
    ++solves;
    if (!e.covariance) continue;
    ++with;
    const Matrix4& c = *e.covariance;
    EXPECT_TRUE(c.isApprox(c.transpose(), 1e-9));
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix4>(c).eigenvalues().minCoeff(), 0.0);
  }
  ASSERT_GT(solves, 0u);
  EXPECT_EQ(with, solves);
  EXPECT_GT(run.report.nees.n, 0u);
  std::printf("three_drone, 30 s: %zu solve outputs, NEES mean %.2f, %.1f%% inside 95%%\n", with,
              run.report.nees.mean, 100 * run.report.nees.inside_95);
}

// Offline replay depends on its inputs only (issue 15): the default solve
// has no wall-clock limit, so a machine busy with two spinning threads gives
// the same estimates, bit for bit, as a quiet one.
TEST(EndToEndTest, ReplayUnderLoadGivesByteIdenticalEstimates) {
  const SwarmLog log = Slice(ThreeDroneLog(), 15.0);
  const SimRun quiet = RunProposed(log);
  std::atomic<bool> stop{false};
  std::vector<std::thread> load;
  for (int i = 0; i < 2; ++i) {
    load.emplace_back([&stop] {
      volatile double x = 1.0;
      while (!stop.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
    });
  }
  const SimRun busy = RunProposed(log);
  stop = true;
  for (auto& t : load) t.join();
  ASSERT_GT(quiet.result.estimates.size(), 100u);
  ASSERT_EQ(quiet.result.estimates.size(), busy.result.estimates.size());
  for (size_t i = 0; i < quiet.result.estimates.size(); ++i) {
    const RelativeEstimate& a = quiet.result.estimates[i];
    const RelativeEstimate& b = busy.result.estimates[i];
    ASSERT_EQ(std::memcmp(&a.t, &b.t, sizeof(a.t)), 0) << "estimate " << i;
    ASSERT_EQ(a.observer, b.observer);
    ASSERT_EQ(a.target, b.target);
    ASSERT_TRUE(a.pose.IsApprox(b.pose, 0.0)) << "estimate " << i << " at t = " << a.t;
  }
}

// The modelled compute latency (issue 15 §5) delays only the real-time
// prediction: a board so slow that no solve finishes within the flight gives
// no prediction at all but the same solve outputs, and a 50× slower board
// starts predicting later than this machine.
TEST(EndToEndTest, ComputeSlowdownHoldsBackOnlyThePrediction) {
  const SwarmLog log = Slice(TwoDroneLog(), 10.0);
  const SimRun now = RunProposed(log);
  const SimRun never = RunProposed(log, false, 1e12);
  const SimRun slow = RunProposed(log, false, 50.0);
  auto split = [](const SimRun& r, RelativeEstimate::Kind kind) {
    std::vector<RelativeEstimate> out;
    for (const auto& e : r.result.estimates) {
      if (e.kind == kind) out.push_back(e);
    }
    return out;
  };
  using Kind = RelativeEstimate::Kind;
  const auto solves_now = split(now, Kind::kSolve), solves_never = split(never, Kind::kSolve);
  ASSERT_GT(solves_now.size(), 10u);
  ASSERT_EQ(solves_now.size(), solves_never.size());
  for (size_t i = 0; i < solves_now.size(); ++i) {
    EXPECT_TRUE(solves_now[i].pose.IsApprox(solves_never[i].pose, 0.0)) << "solve " << i;
  }
  EXPECT_FALSE(split(now, Kind::kPrediction).empty());
  EXPECT_TRUE(split(never, Kind::kPrediction).empty());
  const auto first_now = split(now, Kind::kPrediction), first_slow = split(slow, Kind::kPrediction);
  ASSERT_FALSE(first_slow.empty());
  EXPECT_GT(first_slow.front().t, first_now.front().t);
  std::printf("first prediction: %.2f s now, %.2f s on a 50x slower board\n", first_now.front().t,
              first_slow.front().t);
}

}  // namespace
}  // namespace swarmfuse
