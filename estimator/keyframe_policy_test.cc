#include "estimator/keyframe_policy.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace swarmfuse {
namespace {

VioSample At(DroneId d, Time t, double x, double yaw = 0.0) {
  VioSample s;
  s.t = t;
  s.drone = d;
  s.p = Eigen::Vector3d(x, 0, 1);
  s.q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return s;
}

// A window of one keyframe at t = 0 with drones 0 and 1 at x = 0.
Window OneKeyframe() {
  Window w;
  Keyframe kf;
  kf.id = 0;
  kf.t = 0.0;
  for (DroneId d : {0, 1}) {
    kf.vio[d] = At(d, 0.0, 0.0);
    kf.var[d] = {d, 0};
  }
  w.keyframes().push_back(kf);
  return w;
}

Detection Det(DroneId observer, DroneId target) {
  Detection d;
  d.observer = observer;
  d.target = target;
  return d;
}

KeyframeOptions PaperRules() {
  KeyframeOptions o;
  o.max_interval_s = 0.0;
  o.any_drone_motion = false;
  return o;
}

TEST(KeyframePolicyTest, FirstFrameAndNewDronesAreKeyframes) {
  const KeyframePolicy p(0, PaperRules(), {});
  EXPECT_TRUE(p.IsKeyframe(Window(), 0.0, {{0, At(0, 0, 0)}}, {}));
  const Window w = OneKeyframe();
  EXPECT_FALSE(p.IsKeyframe(w, 0.5, {{0, At(0, 0.5, 0)}, {1, At(1, 0.5, 0)}}, {}));
  EXPECT_TRUE(p.IsKeyframe(w, 0.5, {{0, At(0, 0.5, 0)}, {2, At(2, 0.5, 0)}}, {}));
}

TEST(KeyframePolicyTest, DroneKsMotionBeyondTd0OrTd1WithADetection) {
  const KeyframePolicy p(0, PaperRules(), {});
  const Window w = OneKeyframe();
  auto frame = [](double x0, double x1) {
    return std::map<DroneId, VioSample>{{0, At(0, 1, x0)}, {1, At(1, 1, x1)}};
  };
  EXPECT_FALSE(p.IsKeyframe(w, 1.0, frame(0.39, 0), {}));
  EXPECT_TRUE(p.IsKeyframe(w, 1.0, frame(0.41, 0), {}));
  EXPECT_FALSE(p.IsKeyframe(w, 1.0, frame(0.3, 0), {}));
  EXPECT_TRUE(p.IsKeyframe(w, 1.0, frame(0.3, 0), {Det(1, 0)})) << "a detection of k";
  EXPECT_FALSE(p.IsKeyframe(w, 1.0, frame(0.3, 0), {Det(1, 2)})) << "not involving k";
  EXPECT_FALSE(p.IsKeyframe(w, 1.0, frame(0, 0.5), {})) << "the paper looks at k only";
}

TEST(KeyframePolicyTest, AnyDroneMotionAndMaxInterval) {
  KeyframeOptions o = PaperRules();
  o.any_drone_motion = true;
  o.max_interval_s = 2.0;
  const KeyframePolicy p(0, o, {});
  const Window w = OneKeyframe();
  const std::map<DroneId, VioSample> still = {{0, At(0, 1, 0)}, {1, At(1, 1, 0)}};
  EXPECT_TRUE(p.IsKeyframe(w, 1.0, {{0, At(0, 1, 0)}, {1, At(1, 1, 0.5)}}, {}));
  EXPECT_FALSE(p.IsKeyframe(w, 1.99, still, {}));
  EXPECT_TRUE(p.IsKeyframe(w, 2.0, still, {}));
}

TEST(KeyframePolicyTest, HoverNeedsPruningSmallMotionShortSpanAndAStillDroneK) {
  HoverPruningOptions pr;
  pr.enabled = true;
  const KeyframePolicy p(0, PaperRules(), pr);
  const VariableAnchor v{At(1, 0.0, 0.0), Eigen::Vector3d(0, 0, 1)};
  const Eigen::Vector3d k_still(0, 0, 1), k_moved(0.2, 0, 1);
  EXPECT_TRUE(p.Hovers(1, v, At(1, 1.0, 0.01), k_still));
  EXPECT_FALSE(p.Hovers(1, v, At(1, 1.0, 0.03), k_still)) << "moved 3 cm";
  EXPECT_FALSE(p.Hovers(1, v, At(1, 1.0, 0.0, 0.06), k_still)) << "turned 0.06 rad";
  EXPECT_FALSE(p.Hovers(1, v, At(1, 3.5, 0.0), k_still)) << "longer than max_span_s";
  EXPECT_FALSE(p.Hovers(1, v, At(1, 1.0, 0.0), k_moved)) << "drone k moved 0.2 m";
  EXPECT_TRUE(p.Hovers(0, v, At(0, 1.0, 0.0), k_moved)) << "k's own motion does not count";
  const KeyframePolicy off(0, PaperRules(), HoverPruningOptions{});
  EXPECT_FALSE(off.Hovers(1, v, At(1, 1.0, 0.0), k_still));
}

TEST(KeyframePolicyTest, RejectsInconsistentOptions) {
  KeyframeOptions o;
  o.window_size = 1;
  EXPECT_THROW(KeyframePolicy(0, o, {}), std::invalid_argument);
  o = KeyframeOptions();
  o.td1_m = o.td0_m + 0.1;
  EXPECT_THROW(KeyframePolicy(0, o, {}), std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse
