#include "transport/dds_bus.h"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "tests/testing/dds_isolation.h"
#include "tests/testing/transport_fixtures.h"

namespace swarmfuse::transport {
namespace {

constexpr int kDomain = 42;

DdsOptions Loopback(const std::string& tag) {
  DdsOptions o;
  o.domain = kDomain;
  o.network = DdsOptions::Network::kLoopback;
  o.tag = tag;
  return o;
}

Packet MakePacket(uint32_t seq, int ranges, int detections, int heights = 0) {
  Packet p = testing::VioPacket(1, seq, 100.0 + 0.01 * seq);
  for (int i = 0; i < ranges; ++i) {
    UwbRange r;
    r.t = p.t;
    r.from = 1;
    r.to = 0;
    r.range_m = 2.0;
    p.ranges.push_back(r);
  }
  for (int i = 0; i < detections; ++i) {
    Detection d;
    d.t = p.t;
    d.observer = 1;
    d.target = 0;
    p.detections.push_back(d);
  }
  for (int i = 0; i < heights; ++i) {
    HeightSample h;
    h.t = p.t;
    h.drone = 1;
    h.range_m = 1.0;
    p.heights.push_back(h);
  }
  return p;
}

bool WaitFor(const std::function<bool()>& ok, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return ok();
}

TEST(DdsBusTest, TwoBusesOnLoopbackHearEachOtherButNotThemselves) {
  const std::string tag = testing::UniqueDdsTag("bus");
  DdsBus a(Loopback(tag)), b(Loopback(tag));
  std::mutex mu;
  std::vector<uint32_t> at_b;
  std::atomic<int> at_a{0};
  a.StartReceiving([&](const WireBroadcast&) { ++at_a; });
  b.StartReceiving([&](const WireBroadcast& w) {
    std::lock_guard<std::mutex> lock(mu);
    at_b.push_back(w.seq);
  });
  ASSERT_TRUE(WaitFor([&] { return a.MatchedReaders() == 1 && b.MatchedWriters() == 1; }, 10));
  for (uint32_t i = 0; i < 50; ++i) {
    a.Publish(MakePacket(i, 1, 1));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(WaitFor(
      [&] {
        std::lock_guard<std::mutex> lock(mu);
        return at_b.size() == 50;
      },
      5));
  EXPECT_EQ(at_a.load(), 0);  // ignore-local: a node never hears itself
  std::lock_guard<std::mutex> lock(mu);
  for (uint32_t i = 0; i < 50; ++i) EXPECT_EQ(at_b[i], i);
}

// Tags isolate processes on one domain id: a child publishes under one tag,
// this process listens under another and hears nothing.
TEST(DdsBusTest, DifferentTagsNeverMatch) {
  const pid_t child = fork();  // before any DDS thread exists in this process
  ASSERT_GE(child, 0);
  if (child == 0) {
    DdsBus a(Loopback(testing::UniqueDdsTag("tag-a")));
    for (uint32_t i = 0; i < 100; ++i) {
      a.Publish(MakePacket(i, 0, 0));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    _exit(0);
  }
  DdsBus b(Loopback(testing::UniqueDdsTag("tag-b")));
  std::atomic<int> heard{0};
  b.StartReceiving([&](const WireBroadcast&) { ++heard; });
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(heard.load(), 0);
  EXPECT_EQ(b.MatchedWriters(), 0);
  // One process has one configuration per domain.
  EXPECT_THROW(DdsBus{Loopback(testing::UniqueDdsTag("tag-c"))}, TransportError);
}

// The serialized size the codec reports is what DDS carries: measured on a
// raw reader that takes the serialized samples themselves.
TEST(DdsBusTest, SerializedSizeMatchesTheBytesOnTheWire) {
  const std::string tag = testing::UniqueDdsTag("size");
  DdsBus a(Loopback(tag));
  const dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  ASSERT_GT(pp, 0);
  const dds_entity_t tp = dds_create_topic(pp, &swarmfuse_msgs_msg_dds__Broadcast__desc,
                                           kBroadcastTopic, nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t rd = dds_create_reader(pp, tp, qos, nullptr);
  dds_delete_qos(qos);
  ASSERT_GT(rd, 0);
  ASSERT_TRUE(WaitFor([&] { return a.MatchedReaders() == 1; }, 10));
  struct Shape {
    int ranges, detections, heights;
  };
  const std::vector<Shape> shapes = {{0, 0, 0}, {1, 0, 0}, {3, 0, 0}, {0, 1, 0},
                                     {2, 3, 0}, {0, 0, 1}, {1, 1, 3}};
  for (size_t i = 0; i < shapes.size(); ++i) {
    a.Publish(MakePacket(i, shapes[i].ranges, shapes[i].detections, shapes[i].heights));
  }
  std::vector<uint32_t> sizes;
  WaitFor(
      [&] {
        struct ddsi_serdata* sd[8];
        dds_sample_info_t info[8];
        const int n = dds_takecdr(rd, sd, 8, info, DDS_ANY_STATE);
        for (int k = 0; k < n; ++k) {
          sizes.push_back(ddsi_serdata_size(sd[k]));
          ddsi_serdata_unref(sd[k]);
        }
        return sizes.size() == shapes.size();
      },
      5);
  ASSERT_EQ(sizes.size(), shapes.size());
  for (size_t i = 0; i < shapes.size(); ++i) {
    const Shape& s = shapes[i];
    EXPECT_EQ(sizes[i], SerializedSize(s.ranges, s.detections, s.heights))
        << s.ranges << " ranges, " << s.detections << " detections, " << s.heights << " heights";
  }
  dds_delete(pp);
}

TEST(DdsBusTest, ClearErrors) {
  DdsOptions o;
  o.domain = 999;
  EXPECT_THROW(DdsBus{o}, TransportError);
  o = Loopback("bad tag<>");
  EXPECT_THROW(DdsBus{o}, TransportError);
  EXPECT_THROW(ParseNetwork("wifi"), std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse::transport
