#include "estimator/frame_builder.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace swarmfuse {
namespace {

BroadcastMessage Vio(DroneId d, Time t, double x) {
  VioSample s;
  s.t = t;
  s.drone = d;
  s.p = Eigen::Vector3d(x, 0, 1);
  s.v = Eigen::Vector3d(1, 0, 0);
  return {d, t, s};
}

BroadcastMessage Range(DroneId from, DroneId to, Time t, double r = 3.0) {
  UwbRange u;
  u.t = t;
  u.from = from;
  u.to = to;
  u.range_m = r;
  return {from, t, u};
}

BroadcastMessage Det(DroneId observer, DroneId target, Time t) {
  Detection d;
  d.t = t;
  d.observer = observer;
  d.target = target;
  return {observer, t, d};
}

TEST(FrameBuilderTest, ClockStartsAtDroneKsFirstVioOnTheGridAndWaitsForTheDelay) {
  FrameBuilder fb(0, FrameOptions{});
  EXPECT_FALSE(fb.NextDue(10.0)) << "no VIO of drone k yet";
  fb.OnMessage(Vio(1, 0.003, 0.0));
  EXPECT_FALSE(fb.NextDue(10.0)) << "another drone's VIO does not start the clock";
  fb.OnMessage(Vio(0, 0.013, 0.0));
  EXPECT_FALSE(fb.NextDue(0.05)) << "0.02 is due only delay_s = 0.05 later";
  const auto t = fb.NextDue(0.0700001);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 0.02, 1e-12);
  const auto t2 = fb.NextDue(0.09);
  ASSERT_TRUE(t2);
  EXPECT_NEAR(*t2, 0.03, 1e-12);
  EXPECT_NEAR(*fb.NextDue(0.09), 0.04, 1e-12);
  EXPECT_FALSE(fb.NextDue(0.09));
}

TEST(FrameBuilderTest, FrameInterpolatesEveryDroneAndTakesItsDueMeasurements) {
  FrameBuilder fb(0, FrameOptions{});
  for (DroneId d : {0, 1}) {
    fb.OnMessage(Vio(d, 1.00, 0.0));
    fb.OnMessage(Vio(d, 1.02, 2.0));
  }
  fb.OnMessage(Range(0, 1, 1.009));  // joins the frame at 1.01
  fb.OnMessage(Range(1, 0, 1.011));  // after it: waits
  fb.OnMessage(Range(0, 1, 0.5));    // older than 1.5 periods + 0.05 s: dropped
  fb.OnMessage(Range(0, 0, 1.009));  // a self-range: never buffered
  fb.OnMessage(Det(1, 1, 1.009));    // a self-detection: never buffered
  fb.OnMessage(Det(1, 0, 1.005));
  const auto f = fb.Build(1.01);
  ASSERT_TRUE(f);
  EXPECT_DOUBLE_EQ(f->t, 1.01);
  ASSERT_EQ(f->vio.size(), 2u);
  EXPECT_NEAR(f->vio.at(1).p.x(), 1.0, 1e-12) << "halfway between the samples";
  ASSERT_EQ(f->ranges.size(), 1u);
  EXPECT_DOUBLE_EQ(f->ranges[0].t, 1.009);
  ASSERT_EQ(f->detections.size(), 1u);
  const auto next = fb.Build(1.02);
  ASSERT_TRUE(next);
  ASSERT_EQ(next->ranges.size(), 1u);
  EXPECT_DOUBLE_EQ(next->ranges[0].t, 1.011);
}

TEST(FrameBuilderTest, NoFrameWithoutDroneKsVioButItsMeasurementsAreStillTaken) {
  FrameOptions o;
  o.max_vio_extrapolation_s = 0.1;
  FrameBuilder fb(0, o);
  fb.OnMessage(Vio(0, 1.0, 0.0));
  fb.OnMessage(Range(0, 1, 2.0));
  EXPECT_FALSE(fb.Build(2.0)) << "1 s past drone k's last VIO";
  fb.OnMessage(Vio(0, 2.01, 0.0));
  const auto f = fb.Build(2.01);
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->ranges.empty()) << "consumed by the frame that could not be built";
}

TEST(FrameBuilderTest, DronesOutOfVioAreLeftOutOfTheFrame) {
  FrameBuilder fb(0, FrameOptions{});
  fb.OnMessage(Vio(0, 1.0, 0.0));
  fb.OnMessage(Vio(0, 1.5, 0.0));
  fb.OnMessage(Vio(1, 1.0, 0.0));
  fb.OnMessage(Vio(1, 1.5, 0.0));  // a 0.5 s gap: more than max_vio_gap_s
  const auto f = fb.Build(1.2);
  ASSERT_FALSE(f) << "drone k itself has the gap";
  FrameBuilder fb2(0, FrameOptions{});
  fb2.OnMessage(Vio(0, 1.2, 0.0));
  fb2.OnMessage(Vio(1, 1.0, 0.0));
  fb2.OnMessage(Vio(1, 1.5, 0.0));
  const auto f2 = fb2.Build(1.2);
  ASSERT_TRUE(f2);
  EXPECT_EQ(f2->vio.count(1), 0u);
  EXPECT_TRUE(fb2.VioAt(1, 1.5));
}

TEST(FrameBuilderTest, PredictionMayExtrapolateFurtherThanFrames) {
  FrameOptions o;
  o.max_vio_extrapolation_s = 0.1;
  FrameBuilder fb(0, o);
  fb.OnMessage(Vio(0, 1.0, 0.0));
  EXPECT_FALSE(fb.VioAt(0, 1.2));
  const auto s = fb.VioAt(0, 1.2, 0.3);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->p.x(), 0.2, 1e-12) << "with the last velocity";
}

TEST(FrameBuilderTest, RejectsANonPositiveRate) {
  FrameOptions o;
  o.rate_hz = 0;
  EXPECT_THROW(FrameBuilder(0, o), std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse
