// The replay runner's failure modes and the evaluation of runs that scored
// nothing (issue 16's probe): an estimator that throws in its thread, a log
// beyond the replay's span, duplicated deliveries, and eval's n/a.
#include "eval/replay.h"

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>

#include "eval/metrics.h"

namespace swarmfuse::eval {
namespace {

// Two drones, VIO at 20 Hz for `seconds`, truth equal to VIO.
SwarmLog TwoDrones(double seconds, Time t0 = 0) {
  SwarmLog log;
  log.meta.drones = {0, 1};
  for (int k = 0; k <= seconds * 20; ++k) {
    for (DroneId d : {0, 1}) {
      VioSample v;
      v.t = t0 + 0.05 * k;
      v.drone = d;
      v.p = Eigen::Vector3d(0.05 * k, 2.0 * d, 1);
      log.vio.push_back(v);
      log.groundtruth.push_back({v.t, d, v.p, v.q});
    }
  }
  return log;
}

// Counts messages, predicts the other drone where the truth has it, and
// throws at `throw_at` (drone 1 only).
class FakeEstimator : public RelativeEstimatorInterface {
 public:
  FakeEstimator(DroneId self, Time throw_at) : self_(self), throw_at_(throw_at) {}
  DroneId self() const override { return self_; }
  void OnMessage(const BroadcastMessage& m) override { ++messages[m.sender]; }
  void Advance(Time now, std::vector<RelativeEstimate>*) override {
    if (self_ == 1 && now >= throw_at_) throw std::runtime_error("singular information matrix");
  }
  void Predict(Time now, std::vector<RelativeEstimate>* out) const override {
    RelativeEstimate e;
    e.t = now;
    e.observer = self_;
    e.target = 1 - self_;
    e.pose = Pose4(0, self_ == 0 ? 2.0 : -2.0, 0, 0);
    out->push_back(e);
  }
  std::string name() const override { return "fake"; }
  std::map<DroneId, int> messages;

 private:
  DroneId self_;
  Time throw_at_;
};

EstimatorFactory Fakes(Time throw_at) {
  return [throw_at](DroneId self) { return std::make_unique<FakeEstimator>(self, throw_at); };
}

TEST(ReplayTest, AnEstimatorThatThrowsIsAnErrorWithDroneAndTime) {
  ReplayOptions o;
  o.threads = 2;
  try {
    Replay(TwoDrones(5), Fakes(2.0), o);
    FAIL() << "expected a ReplayError";
  } catch (const ReplayError& e) {
    EXPECT_EQ(e.observer(), 1);
    EXPECT_NEAR(e.t(), 2.0, 1e-9);
    EXPECT_STREQ(e.what(),
                 "the estimator of drone 1 failed at t = 2.000 s: singular information matrix");
  }
}

TEST(ReplayTest, RefusesALogBeyondItsSpan) {
  SwarmLog log = TwoDrones(1);
  log.vio.back().t = 1e12;  // the probe's one huge stamp
  EXPECT_THROW(Replay(log, Fakes(1e9), {}), std::invalid_argument);
}

TEST(ReplayTest, DuplicatedMessagesAreDeliveredTwice) {
  ReplayOptions o;
  o.duplicate_link = [](DroneId, DroneId, Time t) { return std::optional<Time>(t + 0.01); };
  const ReplayResult r = Replay(TwoDrones(1), Fakes(1e9), o);
  EXPECT_EQ(r.messages_sent, 42u);  // each drone's 21 VIO samples to the other
  EXPECT_EQ(r.messages_duplicated, 42u);
}

TEST(EvaluateTest, NothingScoredIsNotAnRmseOfZero) {
  const SwarmLog log = TwoDrones(5);
  // Estimates of another time span: no ground truth around them.
  const ReplayResult r = Replay(TwoDrones(5, 100.0), Fakes(1e9), {});
  const EvalReport report = Evaluate(log, r);
  EXPECT_TRUE(report.nothing_scored());
  EXPECT_EQ(report.scored_fraction, 0.0);
  EXPECT_NE(FormatReport(report).find("n/a"), std::string::npos);
  EXPECT_EQ(FormatReport(report).find("0.000"), std::string::npos) << FormatReport(report);
  EXPECT_EQ(NothingScoredMessage(report),
            "nothing was scored: no estimate overlaps the ground truth (estimates span [100.000, "
            "105.000] s, ground truth [0.000, 5.000] s; an estimate needs the ground truth of "
            "both drones around its time)");
}

TEST(EvaluateTest, ScoredShareAndUnscoredGapPerPair) {
  const SwarmLog log = TwoDrones(10);
  ReplayResult r = Replay(log, Fakes(1e9), {});
  // Drone 0's estimates stop for 3 s from t = 4.
  std::vector<RelativeEstimate> kept;
  for (const RelativeEstimate& e : r.estimates) {
    if (!(e.observer == 0 && e.t >= 4.0 && e.t < 7.0)) kept.push_back(e);
  }
  r.estimates = kept;
  const EvalReport report = Evaluate(log, r);
  ASSERT_EQ(report.pairs.size(), 2u);
  EXPECT_EQ(report.pairs[0].observer, 0);
  EXPECT_NEAR(report.pairs[0].scored_fraction, 71.0 / 101.0, 0.02);
  EXPECT_NEAR(report.pairs[0].longest_unscored_gap_s, 3.0, 0.11);
  EXPECT_NEAR(report.pairs[1].scored_fraction, 1.0, 0.02);
  EXPECT_NE(FormatReport(report).find("pair 0 → 1 went 3.0 s without a scored estimate"),
            std::string::npos)
      << FormatReport(report);
}

}  // namespace
}  // namespace swarmfuse::eval
