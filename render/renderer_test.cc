#include "render/renderer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace swarmfuse::render {
namespace {

CameraModel ForwardCamera() {
  CameraModel full;
  full.fx = full.fy = 430.0;
  full.width = 816;
  full.height = 477;
  // Optical z along body x, x right (-body y), y down (-body z).
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  full.q_body_camera = Eigen::Quaterniond(R);
  return ScaledCamera(full, 320);
}

class RendererTest : public ::testing::Test {
 protected:
  RendererTest()
      : renderer_(RenderOptions{}, ForwardCamera(),
                  MakeRoom({-2, -2, 0.5}, {2, 2, 2}, RoomOptions{}, 3), 3) {}
  Renderer renderer_;
};

TEST(ScaledCameraTest, KeepsTheFieldOfView) {
  const CameraModel c = ForwardCamera();
  EXPECT_EQ(c.width, 320);
  EXPECT_EQ(c.height % 16, 0);
  EXPECT_NEAR(c.fx, 430.0 * 320 / 816, 1e-9);
  EXPECT_NEAR(2 * std::atan(0.5 * c.width / c.fx) * 180 / M_PI, 87.0, 0.2);
}

TEST_F(RendererTest, DroneAheadHasItsBoxAndDepth) {
  std::vector<DronePose> poses(2);
  poses[0].p = {0, 0, 1.5};
  poses[1].p = {2.0, 0, 1.5};
  RenderedImage img;
  renderer_.Render(0, poses, 0, &img);
  ASSERT_EQ(img.color.type(), CV_8UC3);
  ASSERT_EQ(img.depth.type(), CV_16UC1);
  ASSERT_EQ(img.boxes.size(), 1u);
  const TrueBox& b = img.boxes[0];
  const CameraModel& cam = renderer_.camera();
  // 0.35 m wide at 2 m, centred (the camera sits at the body origin).
  EXPECT_NEAR(b.box.width, cam.fx * 0.35 / 2.0, 3.0);
  EXPECT_NEAR(b.box.x + 0.5 * b.box.width, cam.cx, 1.5);
  EXPECT_GT(b.visible_fraction, 0.9);
  // The body's centre column: depth near 2 m minus the body's half depth.
  int valid = 0;
  double sum = 0;
  const int u = static_cast<int>(cam.cx), v = static_cast<int>(cam.cy);
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) {
      const uint16_t d = img.depth.at<uint16_t>(v + dv, u + du);
      if (d == 0) continue;
      ++valid;
      sum += d * 1e-3;
    }
  ASSERT_GT(valid, 5);
  EXPECT_NEAR(sum / valid, 2.0 - 0.05, 0.08);
}

TEST_F(RendererTest, NearerDroneOccludesAndSameFrameIsDeterministic) {
  std::vector<DronePose> poses(3);
  poses[0].p = {0, 0, 1.5};
  poses[1].p = {1.0, 0, 1.5};
  poses[2].p = {3.0, 0, 1.5};
  RenderedImage a, b;
  renderer_.Render(0, poses, 5, &a);
  renderer_.Render(0, poses, 5, &b);
  ASSERT_EQ(a.boxes.size(), 2u);
  EXPECT_GT(a.boxes[0].visible_fraction, 0.9);
  EXPECT_LT(a.boxes[1].visible_fraction, 0.3);
  EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  renderer_.Render(0, poses, 6, &b);
  EXPECT_GT(cv::norm(a.color, b.color, cv::NORM_L1), 0.0);  // new noise each frame
}

}  // namespace
}  // namespace swarmfuse::render
