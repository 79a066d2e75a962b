#include "eval/baselines/range_ekf_estimator.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <map>
#include <random>
#include <variant>

#include "eval/baselines/baseline_test_util.h"
#include "eval/baselines/ground_truth_alignment.h"

namespace swarmfuse::baselines {
namespace {

using testing::MakeSwarm;
using testing::MakeVio;
using testing::Replay;
using testing::SyntheticDrone;
using testing::SyntheticOptions;
using testing::ThreeDrones;
using testing::TrueRelative;

// Central differences of a vector function.
template <int Rows, int Cols, typename F>
Eigen::Matrix<double, Rows, Cols> Numeric(const F& f, const Eigen::Matrix<double, Cols, 1>& x) {
  Eigen::Matrix<double, Rows, Cols> J;
  const double h = 1e-6;
  for (int c = 0; c < Cols; ++c) {
    Eigen::Matrix<double, Cols, 1> xp = x, xm = x;
    xp[c] += h;
    xm[c] -= h;
    J.col(c) = (f(xp) - f(xm)) / (2 * h);
  }
  return J;
}

TEST(RangeEkfModelTest, ProcessJacobiansMatchNumericDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-6, 6), yaw(-2.5, 2.5), vel(-2, 2), rate(-1, 1);
  for (int trial = 0; trial < 100; ++trial) {
    const RelativeState x(pos(rng), pos(rng), yaw(rng));
    RelativeInputs u;
    u << vel(rng), vel(rng), rate(rng), vel(rng), vel(rng), rate(rng);
    Eigen::Matrix3d A;
    InputJacobian B;
    RelativeMotion(x, u, &A, &B);
    const auto fx = [&](const Eigen::Vector3d& xx) { return RelativeMotion(xx, u); };
    const auto fu = [&](const RelativeInputs& uu) { return RelativeMotion(x, uu); };
    EXPECT_LT((A - Numeric<3, 3>(fx, x)).norm(), 1e-7) << A << "\n" << Numeric<3, 3>(fx, x);
    EXPECT_LT((B - Numeric<3, 6>(fu, u)).norm(), 1e-7) << B << "\n" << Numeric<3, 6>(fu, u);

    const double dt = 0.01;
    Eigen::Matrix3d F;
    InputJacobian G;
    PropagateRelativeState(x, u, dt, &F, &G);
    const auto px = [&](const Eigen::Vector3d& xx) { return PropagateRelativeState(xx, u, dt); };
    const auto pu = [&](const RelativeInputs& uu) { return PropagateRelativeState(x, uu, dt); };
    EXPECT_LT((F - Numeric<3, 3>(px, x)).norm(), 1e-7);
    EXPECT_LT((G - Numeric<3, 6>(pu, u)).norm(), 1e-7);

    // Q = B·Σ·Bᵀ·dt: symmetric, positive semi-definite, linear in dt.
    const EkfOptions o;
    const Eigen::Matrix3d Q = ProcessNoise(x, u, dt, o);
    EXPECT_LT((Q - Q.transpose()).norm(), 1e-15);
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Q).eigenvalues().minCoeff(), -1e-15);
    EXPECT_LT((ProcessNoise(x, u, 2 * dt, o) - 2 * Q).norm(), 1e-15);
  }
}

TEST(RangeEkfModelTest, MeasurementJacobianMatchesNumericDifferences) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-6, 6), yaw(-3, 3), dz(-2, 2);
  for (int trial = 0; trial < 100; ++trial) {
    const RelativeState x(pos(rng), pos(rng), yaw(rng));
    const double z = dz(rng);
    Eigen::RowVector3d H;
    const double h = PredictRange(x, z, &H);
    EXPECT_NEAR(h, std::sqrt(x.head<2>().squaredNorm() + z * z), 1e-12);
    const auto f = [&](const Eigen::Vector3d& xx) {
      return Eigen::Matrix<double, 1, 1>(PredictRange(xx, z));
    };
    EXPECT_LT((H - Numeric<1, 3>(f, x)).norm(), 1e-7) << H << "\n" << Numeric<1, 3>(f, x);
    EXPECT_EQ(H[2], 0.0);
  }
  // Coincident drones: clamped norm, finite zero gradient.
  Eigen::RowVector3d H;
  EXPECT_NEAR(PredictRange(RelativeState::Zero(), 0.0, &H), 1e-4, 1e-12);
  EXPECT_TRUE(H.isZero());
}

// The process model, fed the true body-frame velocities and yaw rates,
// reproduces the true relative pose: catches frame and sign mistakes that a
// Jacobian check cannot.
TEST(RangeEkfModelTest, IntegratesTrueRelativeKinematics) {
  const auto drones = ThreeDrones();
  const SyntheticDrone& i = drones[0];
  const SyntheticDrone& j = drones[1];
  const auto rel = [&](double t) {
    const Pose4 p = TrueRelative(i, j, t);
    return RelativeState(p.p().x(), p.p().y(), p.yaw());
  };
  const auto body_vel = [](const SyntheticDrone& d, double t) {
    return Eigen::Vector3d(YawRotation(d.yaw(t)).transpose() * testing::TrueVelocity(d, t));
  };
  const auto yaw_rate = [](const SyntheticDrone& d, double t) {
    return (d.yaw(t + 1e-5) - d.yaw(t - 1e-5)) / 2e-5;
  };
  RelativeState x = rel(0.0);
  const double dt = 1e-3;
  for (int n = 0; n < 20000; ++n) {
    const double t = (n + 0.5) * dt;  // midpoint inputs
    const Eigen::Vector3d vi = body_vel(i, t), vj = body_vel(j, t);
    RelativeInputs u;
    u << vi.x(), vi.y(), yaw_rate(i, t), vj.x(), vj.y(), yaw_rate(j, t);
    x = PropagateRelativeState(x, u, dt);
  }
  const RelativeState truth = rel(20.0);
  EXPECT_LT((x.head<2>() - truth.head<2>()).norm(), 5e-3);
  EXPECT_LT(std::abs(WrapAngle(x[2] - truth[2])), 1e-4);
}

struct Errors {
  double rms_pos = 0, rms_yaw = 0, max_pos = 0, max_yaw = 0;  // m, rad
  double early_pos = 0, early_yaw = 0;                        // at t = 1 s
  int n = 0;
};

// Runs drone 0's EKF over the three-drone swarm and scores its predictions of
// each target after `settle_s`.
// Ranges reach it `range_latency_s` after their stamp.
std::map<DroneId, Errors> RunThreeDrones(unsigned seed, double duration, double settle_s,
                                         double range_latency_s = 0.0) {
  const auto drones = ThreeDrones();
  SyntheticOptions o;
  o.duration_s = duration;
  o.seed = seed;
  auto swarm = MakeSwarm(drones, o);
  // Replay delivers by BroadcastMessage::t; the estimator reads the payload's.
  for (BroadcastMessage& m : swarm.messages) {
    if (std::holds_alternative<UwbRange>(m.payload)) m.t += range_latency_s;
  }
  std::stable_sort(swarm.messages.begin(), swarm.messages.end(),
                   [](const BroadcastMessage& a, const BroadcastMessage& b) { return a.t < b.t; });
  RangeEkfEstimator est(0, {}, HeightOffsetsFromGroundTruth(swarm.log, 0.0));
  std::map<DroneId, Errors> errors;
  Replay(&est, swarm.messages, duration, 0.02, [&](double now) {
    std::vector<RelativeEstimate> out;
    est.Predict(now, &out);
    for (const auto& r : out) {
      Errors& e = errors[r.target];
      const Pose4 truth = TrueRelative(drones[0], drones[r.target], now);
      EXPECT_NEAR(r.pose.p().z(), truth.p().z(), 1e-6);  // heights are given
      const double pe = (r.pose.p() - truth.p()).head<2>().norm();
      const double ye = std::abs(WrapAngle(r.pose.yaw() - truth.yaw()));
      if (std::abs(now - 1.0) < 1e-9) {
        e.early_pos = pe;
        e.early_yaw = ye;
      }
      if (now < settle_s) continue;
      e.rms_pos += pe * pe;
      e.rms_yaw += ye * ye;
      e.max_pos = std::max(e.max_pos, pe);
      e.max_yaw = std::max(e.max_yaw, ye);
      ++e.n;
    }
  });
  for (auto& [id, e] : errors) {
    e.rms_pos = std::sqrt(e.rms_pos / e.n);
    e.rms_yaw = std::sqrt(e.rms_yaw / e.n);
  }
  return errors;
}

TEST(RangeEkfEstimatorTest, ConvergesFromWrongInitialGuessWithRelativeMotion) {
  constexpr double kDeg = M_PI / 180.0;
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto errors = RunThreeDrones(seed, 120.0, 90.0);
    ASSERT_EQ(errors.size(), 2u);
    for (const auto& [target, e] : errors) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " target " << target);
      EXPECT_GT(e.n, 1000);
      // The start (straight ahead, zero yaw) is far off...
      EXPECT_TRUE(e.early_pos > 1.0 || e.early_yaw > 30 * kDeg)
          << e.early_pos << " " << e.early_yaw;
      // ...and after 90 s of relative motion it holds. Measured: RMS
      // 0.05–0.12 m and 0.4–1.3°, worst 0.4 m and 5°.
      EXPECT_LT(e.rms_pos, 0.2);
      EXPECT_LT(e.rms_yaw, 3 * kDeg);
      EXPECT_LT(e.max_pos, 0.6);
      EXPECT_LT(e.max_yaw, 10 * kDeg);
    }
  }
}

TEST(RangeEkfEstimatorTest, LateRangesUpdateTheStateOfTheirOwnTime) {
  const auto on_time = RunThreeDrones(2, 120.0, 90.0);
  const auto late = RunThreeDrones(2, 120.0, 90.0, 0.3);  // within max_range_latency_s
  for (DroneId t : {1, 2}) {
    EXPECT_NEAR(late.at(t).rms_pos, on_time.at(t).rms_pos, 0.01);
    EXPECT_NEAR(late.at(t).rms_yaw, on_time.at(t).rms_yaw, 0.002);
  }
}

TEST(RangeEkfEstimatorTest, CovarianceShrinksAndOutputsAreWellFormed) {
  const auto drones = ThreeDrones();
  SyntheticOptions o;
  o.duration_s = 60.0;
  const auto swarm = MakeSwarm(drones, o);
  RangeEkfEstimator est(0, {}, HeightOffsetsFromGroundTruth(swarm.log, 0.0));
  std::map<DroneId, Eigen::Matrix3d> first_P;
  std::vector<RelativeEstimate> solves =
      Replay(&est, swarm.messages, o.duration_s, 0.02, [&](double) {
        for (DroneId t : est.Targets()) {
          RangeEkfEstimator::FilterView v;
          ASSERT_TRUE(est.GetFilter(t, &v));
          first_P.emplace(t, v.P);
        }
      });
  ASSERT_EQ(est.Targets(), (std::vector<DroneId>{1, 2}));
  for (DroneId t : {1, 2}) {
    RangeEkfEstimator::FilterView v;
    ASSERT_TRUE(est.GetFilter(t, &v));
    const Eigen::Matrix3d& P0 = first_P.at(t);
    EXPECT_LT((v.P.topLeftCorner<2, 2>().trace()), (0.01 * P0.topLeftCorner<2, 2>().trace()));
    EXPECT_LT(v.P(2, 2), 0.01 * P0(2, 2));
    EXPECT_GT(v.P.determinant(), 0.0);
    EXPECT_GT(v.accepted, 1000);
  }
  // One start per target, no restarts.
  const auto inits = est.TakeInitEvents();
  ASSERT_EQ(inits.size(), 2u);
  for (const auto& ev : inits) EXPECT_FALSE(ev.reinit);
  EXPECT_TRUE(est.TakeInitEvents().empty());
  EXPECT_FALSE(est.TakeSolveStats().empty());

  // Solves: kSolve, from drone 0, at most 10 Hz per target, ≥ 9 Hz overall.
  std::map<DroneId, double> last;
  std::map<DroneId, int> count;
  for (const auto& s : solves) {
    EXPECT_EQ(s.kind, RelativeEstimate::Kind::kSolve);
    EXPECT_EQ(s.observer, 0);
    if (last.count(s.target)) {
      EXPECT_GE(s.t - last[s.target], 0.1 - 1e-9);
    }
    last[s.target] = s.t;
    ++count[s.target];
  }
  for (DroneId t : {1, 2}) EXPECT_GT(count[t], 9 * 59);
}

// Two drones set up by hand, for the message-handling tests.
struct Pair {
  SyntheticDrone a, b;
  Pair() {
    a.id = 0;
    a.position = [](double t) {
      return Eigen::Vector3d(std::cos(0.5 * t), std::sin(0.5 * t), 1.0);
    };
    a.yaw = [](double t) { return 0.2 * t; };
    b.id = 7;
    b.position = [](double t) {
      return Eigen::Vector3d(3.0 + 1.5 * std::cos(0.3 * t), 1.0 - 1.5 * std::sin(0.3 * t), 1.2);
    };
    b.yaw = [](double t) { return 0.5 - 0.1 * t; };
  }
  UwbRange Range(double t, DroneId from, DroneId to, double extra = 0.0) const {
    UwbRange r;
    r.t = t;
    r.from = from;
    r.to = to;
    r.range_m = (a.position(t) - b.position(t)).norm() + extra;
    return r;  // std_m NaN: the default σ applies
  }
};

TEST(RangeEkfEstimatorTest, MessagesFromAnUnknownDroneStartANewFilter) {
  const Pair pair;
  RangeEkfEstimator est(0);
  std::vector<RelativeEstimate> solves, out;
  est.OnMessage({0, 0.0, MakeVio(pair.a, 0.0)});
  est.OnMessage({9, 0.0, pair.Range(0.0, 0, 9)});  // drone 9: no VIO heard yet
  est.Advance(0.0, &solves);
  EXPECT_TRUE(est.Targets().empty());
  EXPECT_EQ(est.ranges_without_inputs(), 1);

  est.OnMessage({7, 0.0, MakeVio(pair.b, 0.0)});
  est.OnMessage({7, 0.05, pair.Range(0.05, 7, 0)});  // either direction
  est.Advance(0.05, &solves);
  ASSERT_EQ(est.Targets(), std::vector<DroneId>{7});
  const auto inits = est.TakeInitEvents();
  ASSERT_EQ(inits.size(), 1u);
  EXPECT_EQ(inits[0].target, 7);
  EXPECT_EQ(inits[0].observer, 0);
  EXPECT_FALSE(inits[0].reinit);

  // Started on the measured circle, straight ahead.
  est.Predict(0.05, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].target, 7);
  EXPECT_EQ(out[0].kind, RelativeEstimate::Kind::kPrediction);
  EXPECT_NEAR(out[0].pose.p().norm(), pair.Range(0.05, 0, 7).range_m, 0.05);
  EXPECT_NEAR(out[0].pose.p().z(), 0.2, 1e-9);  // no offsets: VIO z as is

  // Ranges between two other drones are not this drone's business.
  est.OnMessage({7, 0.1, pair.Range(0.1, 7, 9)});
  est.OnMessage({0, 0.1, pair.Range(0.1, 0, 7)});
  est.Advance(0.1, &solves);
  RangeEkfEstimator::FilterView v;
  ASSERT_TRUE(est.GetFilter(7, &v));
  EXPECT_EQ(v.accepted, 1);
  EXPECT_EQ(est.Targets().size(), 1u);
  EXPECT_EQ(est.name(), "range_ekf");
}

TEST(RangeEkfEstimatorTest, NoRangesNoOutputAndNoCrash) {
  const Pair pair;
  RangeEkfEstimator est(0);
  std::vector<RelativeEstimate> solves, out;
  est.Predict(0.0, &out);
  est.Advance(0.0, &solves);
  for (int n = 0; n <= 200; ++n) {
    const double t = n * 0.02;
    est.OnMessage({0, t, MakeVio(pair.a, t)});
    est.OnMessage({7, t, MakeVio(pair.b, t)});
    Detection d;  // ignored by this baseline
    d.observer = 0;
    d.target = 7;
    est.OnMessage({0, t, d});
    est.Advance(t, &solves);
    est.Predict(t, &out);
  }
  EXPECT_TRUE(solves.empty());
  EXPECT_TRUE(out.empty());
  EXPECT_TRUE(est.TakeInitEvents().empty());
  EXPECT_TRUE(est.TakeSolveStats().empty());
}

// Drives the pair for `until` seconds with clean ranges at 20 Hz.
void Drive(const Pair& pair, RangeEkfEstimator* est, double from, double until,
           double extra = 0.0) {
  std::vector<RelativeEstimate> solves;
  for (int n = static_cast<int>(std::round(from * 50)); n <= std::round(until * 50); ++n) {
    const double t = n * 0.02;
    est->OnMessage({0, t, MakeVio(pair.a, t)});
    est->OnMessage({7, t, MakeVio(pair.b, t)});
    if (n % 5 == 2) est->OnMessage({0, t, pair.Range(t, 0, 7, extra)});
    est->Advance(t, &solves);
  }
}

TEST(RangeEkfEstimatorTest, GateRejectsOutliersAndRestartsWhenLost) {
  const Pair pair;
  EkfOptions options;
  options.max_consecutive_rejections = 30;
  RangeEkfEstimator est(0, options);
  Drive(pair, &est, 0.0, 40.0);
  est.TakeInitEvents();
  RangeEkfEstimator::FilterView before;
  ASSERT_TRUE(est.GetFilter(7, &before));
  const Pose4 truth = TrueRelative(pair.a, pair.b, 40.0);
  ASSERT_LT((before.x.head<2>() - truth.p().head<2>()).norm(), 0.2);

  // One range 3 m long: refused, state untouched by it.
  std::vector<RelativeEstimate> solves;
  est.OnMessage({0, 40.01, pair.Range(40.01, 0, 7, 3.0)});
  est.Advance(40.01, &solves);
  RangeEkfEstimator::FilterView after;
  ASSERT_TRUE(est.GetFilter(7, &after));
  EXPECT_EQ(after.rejected, before.rejected + 1);
  EXPECT_EQ(after.accepted, before.accepted);
  EXPECT_TRUE(est.TakeInitEvents().empty());

  // Ranges that stay 3 m long: after 30 refusals the filter restarts.
  Drive(pair, &est, 40.02, 45.0, 3.0);
  const auto inits = est.TakeInitEvents();
  ASSERT_EQ(inits.size(), 1u);
  EXPECT_TRUE(inits[0].reinit);
  EXPECT_EQ(inits[0].target, 7);
}

TEST(RangeEkfEstimatorTest, SparseRangesRestartAfterLostTimeNotCount) {
  // One range every 4 s (MiLUV's inter-drone rate): 50 refusals would take
  // 200 s; three refusals spanning lost_after_s restart the filter.
  const Pair pair;
  RangeEkfEstimator est(0);
  Drive(pair, &est, 0.0, 40.0);
  est.TakeInitEvents();
  std::vector<RelativeEstimate> solves;
  int refused_ranges = 0;
  for (int n = 2001; n <= 50 * 60; ++n) {
    const double t = n * 0.02;
    est.OnMessage({0, t, MakeVio(pair.a, t)});
    est.OnMessage({7, t, MakeVio(pair.b, t)});
    if (n % 200 == 0) {
      est.OnMessage({0, t, pair.Range(t, 0, 7, 3.0)});
      ++refused_ranges;
    }
    est.Advance(t, &solves);
    if (!est.TakeInitEvents().empty()) break;
  }
  EXPECT_EQ(refused_ranges, est.options().min_rejections_to_restart);
}

// The known weakness: without relative motion the relative yaw is
// unobservable and the bearing stays unknown.
TEST(RangeEkfEstimatorTest, WithoutRelativeMotionYawStaysUnknown) {
  Pair pair;
  pair.a.position = [](double) { return Eigen::Vector3d(0.0, 0.0, 1.0); };
  pair.a.yaw = [](double) { return 0.0; };
  pair.b.position = [](double) { return Eigen::Vector3d(2.0, 2.0, 1.0); };
  RangeEkfEstimator est(0);
  Drive(pair, &est, 0.0, 30.0);
  RangeEkfEstimator::FilterView v;
  ASSERT_TRUE(est.GetFilter(7, &v));
  EXPECT_GE(std::sqrt(v.P(2, 2)), est.options().initial_yaw_std_rad);
  // Radially pinned by the ranges, tangentially as unknown as at the start.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(v.P.topLeftCorner<2, 2>());
  EXPECT_LT(std::sqrt(eig.eigenvalues()[0]), 0.05);
  EXPECT_GT(std::sqrt(eig.eigenvalues()[1]), 2.0);
  EXPECT_NEAR(v.x.head<2>().norm(), std::sqrt(8.0), 0.05);
}

}  // namespace
}  // namespace swarmfuse::baselines
