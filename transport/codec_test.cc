#include "transport/codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/testing/transport_fixtures.h"

namespace swarmfuse::transport {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

Packet SamplePacket() {
  Packet p = testing::VioPacket(1, 7, 1234.56);
  VioSample& v = *p.vio;
  v.p = {1.5, -2.25, 1.125};
  v.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  v.v = {0.5, 0.25, -0.125};
  UwbRange r;
  r.t = p.t - 0.004;
  r.from = 1;
  r.to = 2;
  r.range_m = 3.75;
  r.std_m = 0.08;
  r.from_antenna = 1;
  p.ranges = {r};
  Detection d;
  d.t = p.t - 0.008;
  d.observer = 1;
  d.target = kAnonymousDrone;
  d.p = {2.0, 0.5, -0.25};
  d.cov << 0.02, 0.001, 0, 0.001, 0.01, 0, 0, 0, 0.03;
  p.detections = {d};
  return p;
}

DecodeContext Context() { return testing::ThreeDroneReceiver(); }

TEST(CodecTest, RoundTripKeepsEverythingToFloatPrecision) {
  const Packet in = SamplePacket();
  const WireSample w(in);
  const DecodeResult r = Decode(w.sample(), Context());
  ASSERT_TRUE(r.packet) << r.detail;
  const Packet& out = *r.packet;
  EXPECT_EQ(out.sender, 1);
  EXPECT_EQ(out.seq, 7u);
  EXPECT_EQ(out.t, in.t);  // the stamp travels as a double
  ASSERT_TRUE(out.vio);
  EXPECT_NEAR((out.vio->p - in.vio->p).norm(), 0, 1e-6);
  EXPECT_NEAR((out.vio->v - in.vio->v).norm(), 0, 1e-6);
  EXPECT_NEAR(out.vio->q.angularDistance(in.vio->q), 0, 1e-6);
  ASSERT_EQ(out.ranges.size(), 1u);
  EXPECT_NEAR(out.ranges[0].t, in.ranges[0].t, 1e-7);
  EXPECT_NEAR(out.ranges[0].range_m, 3.75, 1e-6);
  EXPECT_NEAR(out.ranges[0].std_m, 0.08, 1e-7);
  EXPECT_EQ(out.ranges[0].to, 2);
  EXPECT_EQ(out.ranges[0].from, 1);
  EXPECT_EQ(out.ranges[0].from_antenna, 1);
  ASSERT_EQ(out.detections.size(), 1u);
  EXPECT_EQ(out.detections[0].target, kAnonymousDrone);
  EXPECT_EQ(out.detections[0].observer, 1);
  EXPECT_NEAR((out.detections[0].cov - in.detections[0].cov).norm(), 0, 1e-8);
  EXPECT_EQ(out.Messages().size(), 3u);
}

TEST(CodecTest, UnknownRangeStdTravelsAsZeroAndComesBackUnknown) {
  Packet in = SamplePacket();
  in.ranges[0].std_m = kUnknown;
  const WireSample w(in);
  EXPECT_EQ(w.sample().ranges._buffer[0].std_m, 0.0f);
  const DecodeResult r = Decode(w.sample(), Context());
  ASSERT_TRUE(r.packet);
  EXPECT_TRUE(std::isnan(r.packet->ranges[0].std_m));
}

TEST(CodecTest, RefusesToEncodeWhatTheWireCannotHold) {
  Packet p = SamplePacket();
  p.sender = 70000;
  EXPECT_THROW(WireSample{p}, std::invalid_argument);
  p = SamplePacket();
  p.ranges.assign(kMaxRangesPerPacket + 1, p.ranges[0]);
  EXPECT_THROW(WireSample{p}, std::invalid_argument);
}

// Each malformed sample is refused with its own reason, never accepted.
void ExpectReject(WireSample& w, Reject why, const DecodeContext& c = Context()) {
  w.Relink();
  const DecodeResult r = Decode(w.sample(), c);
  EXPECT_FALSE(r.packet);
  EXPECT_EQ(r.reject, why) << RejectName(r.reject) << ": " << r.detail;
  EXPECT_FALSE(r.detail.empty());
}

TEST(CodecTest, RejectsStrangersAndImpostors) {
  WireSample a(SamplePacket());
  a.mutable_sample().sender = 9;
  ExpectReject(a, Reject::kUnknownDrone);
  WireSample b(SamplePacket());
  b.ranges()[0].to = 9;
  ExpectReject(b, Reject::kUnknownDrone);
  WireSample c(SamplePacket());
  c.detections()[0].target = 1;  // the observer itself
  ExpectReject(c, Reject::kUnknownDrone);
  WireSample d(SamplePacket());
  d.mutable_sample().sender = 0;  // claims the receiver's own id
  d.ranges().clear();
  d.detections().clear();
  ExpectReject(d, Reject::kOwnId);
}

TEST(CodecTest, RejectsNonFiniteNumbersAnywhere) {
  WireSample a(SamplePacket());
  a.mutable_sample().t = std::numeric_limits<double>::infinity();
  ExpectReject(a, Reject::kNonFinite);
  WireSample b(SamplePacket());
  b.mutable_sample().p[1] = kNaN;
  ExpectReject(b, Reject::kNonFinite);
  WireSample c(SamplePacket());
  c.ranges()[0].range_m = kNaN;
  ExpectReject(c, Reject::kNonFinite);
  WireSample d(SamplePacket());
  d.detections()[0].cov[3] = std::numeric_limits<float>::infinity();
  ExpectReject(d, Reject::kNonFinite);
  WireSample e(SamplePacket());
  e.detections()[0].dt = kNaN;
  ExpectReject(e, Reject::kNonFinite);
}

TEST(CodecTest, RejectsValuesNoSensorGives) {
  WireSample a(SamplePacket());
  a.mutable_sample().p[0] = 3e38f;
  ExpectReject(a, Reject::kOutOfRange);
  WireSample b(SamplePacket());
  b.ranges()[0].range_m = -1.0f;
  ExpectReject(b, Reject::kOutOfRange);
  WireSample c(SamplePacket());
  c.ranges()[0].dt = 100.0f;
  ExpectReject(c, Reject::kOutOfRange);
  WireSample d(SamplePacket());
  d.mutable_sample().q[3] = 3.0f;
  ExpectReject(d, Reject::kBadQuaternion);
  WireSample e(SamplePacket());
  e.detections()[0].cov[0] = -0.01f;
  ExpectReject(e, Reject::kBadCovariance);
  WireSample f(SamplePacket());
  f.detections()[0].cov[0] = 1e30f;  // finite but absurd
  ExpectReject(f, Reject::kBadCovariance);
  WireSample g(SamplePacket());
  g.detections()[0].cov[1] = 1.0f;  // symmetric, not positive definite
  ExpectReject(g, Reject::kBadCovariance);
  WireSample h(SamplePacket());
  h.mutable_sample().flags = 0x80;
  ExpectReject(h, Reject::kBadFlags);
}

TEST(CodecTest, RejectsOversizedAndHollowSequences) {
  WireSample a(SamplePacket());
  a.ranges().assign(kMaxRangesPerPacket + 1, a.ranges()[0]);
  ExpectReject(a, Reject::kOversize);
  WireSample b(SamplePacket());
  b.Relink();
  b.mutable_sample().detections._length = 5;  // says 5, holds 1
  b.mutable_sample().detections._buffer = nullptr;
  const DecodeResult r = Decode(b.sample(), Context());
  EXPECT_FALSE(r.packet);
  EXPECT_EQ(r.reject, Reject::kOversize);
}

TEST(CodecTest, SerializedSizeOfTheLayout) {
  // 4 header + 56 VIO block + 4 + 16/range + 4 + 44/detection (42 bytes and
  // 2 of padding before the next one or the end) + 4 + 12/height.
  EXPECT_EQ(SerializedSize(0, 0), 72u);
  EXPECT_EQ(SerializedSize(2, 0), 104u);
  EXPECT_EQ(SerializedSize(0, 1), 116u);
  EXPECT_EQ(SerializedSize(1, 2), 176u);
  EXPECT_EQ(SerializedSize(0, 0, 2), 96u);
}

// A downward range sensor's heights travel like ranges: stamp offset, value,
// σ (≤ 0 on the wire: unknown); refused when not finite or absurd.
TEST(CodecTest, HeightsRoundTripAndBadOnesAreRefused) {
  Packet in = SamplePacket();
  HeightSample h;
  h.t = in.t - 0.02;
  h.drone = 1;
  h.range_m = 1.25;
  h.std_m = 0.045;
  in.heights = {h, h};
  in.heights[1].std_m = kUnknown;
  const WireSample w(in);
  const DecodeResult r = Decode(w.sample(), Context());
  ASSERT_TRUE(r.packet) << r.detail;
  ASSERT_EQ(r.packet->heights.size(), 2u);
  const HeightSample& out = r.packet->heights[0];
  EXPECT_EQ(out.drone, 1);
  EXPECT_NEAR(out.t, h.t, 1e-7);
  EXPECT_NEAR(out.range_m, 1.25, 1e-6);
  EXPECT_NEAR(out.std_m, 0.045, 1e-7);
  EXPECT_TRUE(std::isnan(r.packet->heights[1].std_m));
  EXPECT_EQ(r.packet->Messages().size(), 5u);  // VIO, range, detection, 2 heights

  WireSample bad(in);
  bad.heights()[0].range_m = -1.0f;
  bad.Relink();
  ExpectReject(bad, Reject::kOutOfRange);
  bad.heights()[0].range_m = std::numeric_limits<float>::quiet_NaN();
  ExpectReject(bad, Reject::kNonFinite);
  WireSample many(in);
  many.heights().assign(kMaxHeightsPerPacket + 1, many.heights()[0]);
  ExpectReject(many, Reject::kOversize);
}

}  // namespace
}  // namespace swarmfuse::transport
