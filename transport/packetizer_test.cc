#include "transport/packetizer.h"

#include <gtest/gtest.h>

namespace swarmfuse::transport {
namespace {

BroadcastMessage Vio(Time t) {
  VioSample v;
  v.t = t;
  v.drone = 3;
  return {3, t, v};
}
BroadcastMessage Range(Time t) {
  UwbRange r;
  r.t = t;
  r.from = 3;
  r.to = 4;
  r.range_m = 1;
  return {3, t, r};
}

TEST(PacketizerTest, OnePacketPerVioSampleCarryingTheMeasurementsBeforeIt) {
  Packetizer p(3, {Vio(0.00), Range(0.003), Range(0.006), Vio(0.01), Vio(0.02)});
  std::vector<Packet> out;
  p.Due(0.0, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].vio);
  p.Due(0.009, &out);
  EXPECT_EQ(out.size(), 1u);  // the ranges wait for the next VIO sample
  p.Due(0.02, &out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[1].ranges.size(), 2u);
  EXPECT_DOUBLE_EQ(out[1].t, 0.01);
  EXPECT_EQ(out[1].seq, 1u);
  EXPECT_EQ(out[2].seq, 2u);
  EXPECT_TRUE(p.done());
}

// A downward range sensor's heights ride with the next VIO sample, like
// ranges, and Messages() hands them back to the receiver's estimator.
TEST(PacketizerTest, HeightsTravelWithTheNextVioSample) {
  HeightSample h;
  h.t = 0.004;
  h.drone = 3;
  h.range_m = 1.5;
  Packetizer p(3, {Vio(0.00), {3, h.t, h}, Range(0.006), Vio(0.01)});
  std::vector<Packet> out;
  p.Due(0.01, &out);
  ASSERT_EQ(out.size(), 2u);
  ASSERT_EQ(out[1].heights.size(), 1u);
  EXPECT_DOUBLE_EQ(out[1].heights[0].range_m, 1.5);
  const std::vector<BroadcastMessage> m = out[1].Messages();
  ASSERT_EQ(m.size(), 3u);  // VIO, range, height
  EXPECT_TRUE(std::holds_alternative<HeightSample>(m[2].payload));
  EXPECT_TRUE(p.done());
}

TEST(PacketizerTest, MeasurementsGoAloneWhenNoVioComes) {
  Packetizer p(3, {Vio(0.0), Range(0.01), Range(0.015), Vio(1.0)});
  std::vector<Packet> out;
  p.Due(0.025, &out);
  ASSERT_EQ(out.size(), 1u);
  p.Due(0.031, &out);  // the first range has waited max_hold_s
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FALSE(out[1].vio);
  EXPECT_EQ(out[1].ranges.size(), 2u);
  EXPECT_DOUBLE_EQ(out[1].t, 0.015);  // the newest measurement's stamp
}

TEST(PacketizerTest, FullPacketsSplitAndLateStartsSkip) {
  std::vector<BroadcastMessage> own;
  for (int i = 0; i < 5; ++i) own.push_back(Range(0.001 * i));
  PacketizerOptions o;
  o.max_ranges = 2;
  Packetizer p(3, own, o);
  p.SkipBefore(0.0015);  // a node started at 1.5 ms never measured the first two
  std::vector<Packet> out;
  p.Due(1.0, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].ranges.size(), 2u);
  EXPECT_EQ(out[1].ranges.size(), 1u);
  EXPECT_THROW(Packetizer(4, own), std::invalid_argument);  // not drone 4's messages
}

}  // namespace
}  // namespace swarmfuse::transport
