#include "transport/inbox.h"

#include <gtest/gtest.h>

#include "tests/testing/transport_fixtures.h"

namespace swarmfuse::transport {
namespace {

using testing::VioPacket;

DecodeContext Context() { return testing::ThreeDroneReceiver(); }

InboxOptions NoDelay() {
  InboxOptions o;
  o.use_comm_model = false;
  return o;
}

void Receive(Inbox& in, const Packet& p, Time now) {
  const WireSample w(p);
  in.OnSample(w.sample(), now);
}

TEST(InboxTest, DeliversAtOnceWithoutALinkModelAndCountsSequenceGaps) {
  Inbox in(Context(), NoDelay());
  Receive(in, VioPacket(1, 0, 10.0), 10.0);
  Receive(in, VioPacket(1, 3, 10.03), 10.03);  // 1 and 2 were lost
  const auto msgs = in.TakeDue(10.03);
  EXPECT_EQ(msgs.size(), 2u);
  const LinkStats s = in.stats();
  EXPECT_EQ(s.senders.at(1).packets, 2u);
  EXPECT_EQ(s.senders.at(1).seq_gaps, 2u);
  EXPECT_EQ(s.senders.at(1).bytes, 2 * SerializedSize(0, 0));
  EXPECT_EQ(s.Rejected(), 0u);
}

TEST(InboxTest, RefusesTimeGoingBackwardsAndStampsFarFromItsClock) {
  Inbox in(Context(), NoDelay());
  Receive(in, VioPacket(1, 0, 10.0), 10.0);
  Receive(in, VioPacket(1, 1, 9.5), 10.01);
  Receive(in, VioPacket(2, 0, 1e300), 10.02);
  Receive(in, VioPacket(2, 0, 10.0 - 60.0), 10.02);
  const LinkStats s = in.stats();
  EXPECT_EQ(s.rejected[static_cast<int>(Reject::kTimeBackwards)], 1u);
  EXPECT_EQ(s.rejected[static_cast<int>(Reject::kClockSkew)], 2u);
  EXPECT_EQ(in.TakeDue(20.0).size(), 1u);
  // A restarted sender (sequence from 0 again, later stamps) is welcome.
  Receive(in, VioPacket(1, 0, 12.0), 12.0);
  EXPECT_EQ(in.stats().senders.at(1).restarts, 1u);
  EXPECT_EQ(in.TakeDue(12.0).size(), 1u);
}

TEST(InboxTest, TheDelayStageAddsTheModelledLatencyToTheReceiveTime) {
  InboxOptions o;
  o.comm.link = {0.0, 40.0, 0.0};  // no loss, 40 ms, no jitter
  Inbox in(Context(), o);
  Receive(in, VioPacket(1, 0, 10.0), 10.005);  // the network took 5 ms
  EXPECT_TRUE(in.TakeDue(10.044).empty());
  EXPECT_EQ(in.TakeDue(10.0451).size(), 1u);
}

TEST(InboxTest, LossOnlyWhereTheNetworkDoesNotLoseAlready) {
  InboxOptions o;
  o.comm.link = {0.3, 0.0, 0.0};
  Inbox lossy(Context(), o);
  o.apply_loss = false;
  Inbox lossless(Context(), o);
  for (uint32_t i = 0; i < 2000; ++i) {
    Receive(lossy, VioPacket(1, i, 10.0 + i * 0.01), 10.0 + i * 0.01);
    Receive(lossless, VioPacket(1, i, 10.0 + i * 0.01), 10.0 + i * 0.01);
  }
  const double lost = lossy.stats().senders.at(1).stage_lost / 2000.0;
  EXPECT_NEAR(lost, 0.3, 0.04);
  EXPECT_EQ(lossless.stats().senders.at(1).stage_lost, 0u);
  EXPECT_EQ(lossless.TakeDue(100.0).size(), 2000u);
}

}  // namespace
}  // namespace swarmfuse::transport
