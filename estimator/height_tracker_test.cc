#include "estimator/height_tracker.h"

#include <gtest/gtest.h>

namespace swarmfuse {
namespace {

// Drone 1's VIO at 100 Hz, climbing at 0.1 m/s from z = 2 (its VIO frame
// puts the floor at z = 0.5).
FrameBuilder ClimbingVio() {
  FrameBuilder frames(1, FrameOptions{});
  for (int i = 0; i <= 1000; ++i) {
    VioSample s;
    s.t = 0.01 * i;
    s.drone = 1;
    s.p = Eigen::Vector3d(0, 0, 2.0 + 0.1 * s.t);
    frames.OnMessage({1, s.t, s});
  }
  return frames;
}

std::vector<HeightSample> Samples(int n, double every_s) {
  std::vector<HeightSample> out;
  for (int i = 0; i < n; ++i) {
    const Time t = every_s * i;
    // Every 4th reads an obstacle top 0.6 m short.
    out.push_back({t, 1, 1.5 + 0.1 * t - (i % 4 == 0 ? 0.6 : 0.0), kUnknown});
  }
  return out;
}

TEST(HeightTrackerTest, TheFloorIsARobustMedianOnceThereAreEnoughSamples) {
  const FrameBuilder frames = ClimbingVio();
  HeightOptions o;
  o.min_floor_samples = 30;
  HeightTracker tracker(o);
  tracker.Add(Samples(29, 0.1), frames);
  EXPECT_FALSE(tracker.Floor(1).has_value());
  EXPECT_TRUE(tracker.Floors().empty());
  tracker.Add({{2.9, 1, 1.79, kUnknown}}, frames);
  ASSERT_TRUE(tracker.Floor(1).has_value());
  EXPECT_NEAR(*tracker.Floor(1), 0.5, 1e-9);  // a quarter of obstacle hits moves nothing
  EXPECT_EQ(tracker.Floors().size(), 1u);
  EXPECT_FALSE(tracker.Floor(2).has_value());
}

TEST(HeightTrackerTest, HeightAtTakesTheNearestSampleMovedByTheVioZ) {
  const FrameBuilder frames = ClimbingVio();
  HeightOptions o;
  o.max_gap_s = 0.1;
  o.sigma_m = 0.07;
  HeightTracker tracker(o);
  tracker.Add({{1.0, 1, 1.6, kUnknown}, {1.2, 1, 1.62, 0.02}}, frames);
  // At 1.05 s (VIO z 2.105) the 1.0 s sample (VIO z 2.1) is nearest.
  const auto h = tracker.HeightAt(1, 1.05, 2.105);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->first, 1.605, 1e-9);
  EXPECT_EQ(h->second, 0.07);  // the default σ: the sample has none
  const auto later = tracker.HeightAt(1, 1.18, 2.118);
  ASSERT_TRUE(later.has_value());
  EXPECT_NEAR(later->first, 1.618, 1e-9);
  EXPECT_EQ(later->second, 0.02);
  EXPECT_FALSE(tracker.HeightAt(1, 1.35, 2.135).has_value());  // 0.15 s from the nearest
  EXPECT_FALSE(tracker.HeightAt(2, 1.0, 0.0).has_value());
}

TEST(HeightTrackerTest, OldSamplesLeaveTheWindowAndSwitchedOffKeepsNothing) {
  const FrameBuilder frames = ClimbingVio();
  HeightOptions o;
  o.min_floor_samples = 5;
  o.floor_window_s = 1.0;
  HeightTracker tracker(o);
  tracker.Add(Samples(100, 0.1), frames);  // 0 .. 9.9 s: 11 in the last second
  ASSERT_TRUE(tracker.Floor(1).has_value());
  EXPECT_FALSE(tracker.HeightAt(1, 5.0, 2.5).has_value());
  o.use = false;
  HeightTracker off(o);
  off.Add(Samples(100, 0.1), frames);
  EXPECT_FALSE(off.Floor(1).has_value());
  o.use = true;
  o.sigma_m = 0.0;
  EXPECT_THROW(HeightTracker{o}, std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse
