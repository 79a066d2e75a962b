// The replay runner's failure modes and the evaluation of runs that scored
// nothing (issue 16's probe): an estimator that throws in its thread, a log
// beyond the replay's span, duplicated deliveries, and eval's n/a.
#include "eval/replay.h"

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <utility>
#include <variant>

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
  for (const bool lockstep : {false, true}) {
    SCOPED_TRACE(lockstep ? "lockstep (labelled broadcast)" : "in parallel");
    ReplayOptions o;
    o.threads = 2;
    o.labelled_broadcast = lockstep;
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

// Labels its own anonymous detections as the other drone's (sent after its
// next Advance) and records, in *received, the detections others sent it.
class Labeller : public FakeEstimator {
 public:
  using Received = std::vector<std::pair<Time, Detection>>;  // stamp, detection
  Labeller(DroneId self, Received* received) : FakeEstimator(self, 1e9), received_(received) {}
  void OnMessage(const BroadcastMessage& m) override {
    const auto* d = std::get_if<Detection>(&m.payload);
    if (!d) return;
    if (m.sender != self()) {
      received_->push_back({m.t, *d});
    } else if (d->target == kAnonymousDrone) {
      pending_.push_back(*d);
      pending_.back().target = 1 - self();
    }
  }
  void Advance(Time, std::vector<RelativeEstimate>*) override {
    outgoing_.insert(outgoing_.end(), pending_.begin(), pending_.end());
    pending_.clear();
  }
  std::vector<Detection> TakeOutgoingDetections() override { return std::exchange(outgoing_, {}); }

 private:
  Received* received_;
  std::vector<Detection> pending_, outgoing_;
};

TEST(ReplayTest, LabelledBroadcastSendsTheObserversLabelsWhenItLabelledThem) {
  SwarmLog log = TwoDrones(2);
  for (int k = 0; k < 10; ++k) {
    Detection d;
    d.t = 0.103 + 0.1 * k;  // between two ticks
    d.observer = 0;
    d.p = Eigen::Vector3d(0, 2, 0);
    log.detections.push_back(d);
  }
  for (const bool labelled : {false, true}) {
    SCOPED_TRACE(labelled ? "labelled broadcast" : "raw broadcast");
    ReplayOptions o;
    o.labelled_broadcast = labelled;
    std::map<DroneId, Labeller::Received> received;
    Replay(
        log, [&](DroneId self) { return std::make_unique<Labeller>(self, &received[self]); }, o);
    EXPECT_TRUE(received[0].empty());
    ASSERT_EQ(received[1].size(), 10u);
    for (size_t k = 0; k < received[1].size(); ++k) {
      const auto& [stamp, d] = received[1][k];
      EXPECT_NEAR(d.t, 0.103 + 0.1 * k, 1e-12);
      if (!labelled) {
        EXPECT_EQ(d.target, kAnonymousDrone);
        EXPECT_EQ(stamp, d.t);
        continue;
      }
      // Labelled by drone 0 at its first tick after the detection, and sent then.
      EXPECT_EQ(d.target, 1);
      EXPECT_NEAR(stamp, 0.11 + 0.1 * k, 1e-9);
    }
  }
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
