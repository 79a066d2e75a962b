#include "frontend/frontend.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "frontend/depth.h"
#include "frontend/detector.h"
#include "frontend/tracker.h"

namespace swarmfuse::frontend {
namespace {

StereoCamera TestCamera() {
  StereoCamera c;
  c.camera.fx = c.camera.fy = 430.0 * 320 / 816;
  c.camera.width = 320;
  c.camera.height = 192;
  c.camera.cx = 159.5;
  c.camera.cy = 95.5;
  return c;
}

std::string DefaultModel() { return SWARMFUSE_DEFAULT_DETECTOR_MODEL; }

TEST(OutlierTest, RejectsInjectedBoxesOfTheWrongSize) {
  const StereoCamera cam = TestCamera();
  const OutlierOptions opts;
  const double z = 2.0, fx = cam.camera.fx;
  auto box = [&](double width_m) {
    const double w = fx * width_m / z;
    return cv::Rect2d(100, 80, w, 0.4 * w);
  };
  EXPECT_TRUE(BoxSizePlausible(box(0.35), z, cam.camera, opts));   // side view
  EXPECT_TRUE(BoxSizePlausible(box(0.49), z, cam.camera, opts));   // diagonal view
  EXPECT_FALSE(BoxSizePlausible(box(1.2), z, cam.camera, opts));   // 3x too big
  EXPECT_FALSE(BoxSizePlausible(box(0.12), z, cam.camera, opts));  // a third
  // Cut by the image border: only "too big" is tested.
  EXPECT_TRUE(BoxSizePlausible(cv::Rect2d(0, 80, 5, 5), z, cam.camera, opts));
  EXPECT_FALSE(BoxSizePlausible(cv::Rect2d(0, 80, fx * 1.2 / z, 10), z, cam.camera, opts));
}

// A box narrower than a side-on drone at its depth (by at most the outlier
// ratio) is grown to it about its centre; a third of a drone, a cut box or
// the option off leave it as it is.
TEST(OutlierTest, GrowsANarrowBoxToASideOnDrone) {
  const StereoCamera cam = TestCamera();
  OutlierOptions opts;
  opts.grow_narrow_boxes = true;
  const double z = 2.9, fx = cam.camera.fx, side = fx * opts.drone_width_m / z;
  const cv::Rect2d part(150, 90, 0.75 * side, 6);
  const cv::Rect2d grown = GrowNarrowBox(part, z, cam.camera, opts);
  EXPECT_NEAR(grown.width, side, 1e-9);
  EXPECT_NEAR(grown.height, 6 / 0.75, 1e-9);
  EXPECT_NEAR(grown.x + 0.5 * grown.width, part.x + 0.5 * part.width, 1e-9);
  EXPECT_NEAR(grown.y + 0.5 * grown.height, part.y + 0.5 * part.height, 1e-9);
  EXPECT_TRUE(BoxSizePlausible(grown, z, cam.camera, opts));
  const cv::Rect2d third(150, 90, side / 3, 4), cut(0, 90, 0.75 * side, 6);
  EXPECT_EQ(GrowNarrowBox(third, z, cam.camera, opts), third);
  EXPECT_EQ(GrowNarrowBox(cut, z, cam.camera, opts), cut);
  const cv::Rect2d whole(150, 90, 1.2 * side, 8);
  EXPECT_EQ(GrowNarrowBox(whole, z, cam.camera, opts), whole);
  opts.grow_narrow_boxes = false;
  EXPECT_EQ(GrowNarrowBox(part, z, cam.camera, opts), part);
}

TEST(DepthTest, SurvivesABackgroundCentrePixel) {
  const StereoCamera cam = TestCamera();
  // Wall at 4 m; a drone at 2 m whose box centre sees the wall through the
  // gap between its arms: an X of drone pixels.
  cv::Mat depth(192, 320, CV_16UC1, cv::Scalar(4000));
  const cv::Rect2d box(140, 80, 40, 16);
  cv::line(depth, {140, 80}, {180, 96}, cv::Scalar(2000), 3);
  cv::line(depth, {140, 96}, {180, 80}, cv::Scalar(2010), 3);
  depth.at<uint16_t>(88, 160) = 4000;
  depth.at<uint16_t>(88, 159) = 4000;
  ASSERT_EQ(depth.at<uint16_t>(88, 160), 4000);
  std::vector<float> scratch;
  const BoxDepth d = ReadBoxDepth(depth, box, cam, DepthOptions{}, &scratch);
  ASSERT_TRUE(d.valid);
  EXPECT_NEAR(d.z_m, 2.0, 0.015);
  EXPECT_LT(d.cluster_px, d.valid_px);
  // A few nearer noise pixels are not a drone.
  depth.at<uint16_t>(85, 150) = 900;
  EXPECT_NEAR(ReadBoxDepth(depth, box, cam, DepthOptions{}, &scratch).z_m, 2.0, 0.015);
  // No valid depth: no reading.
  cv::Mat holes(192, 320, CV_16UC1, cv::Scalar(0));
  EXPECT_FALSE(ReadBoxDepth(holes, box, cam, DepthOptions{}, &scratch).valid);
}

// A textured wall (blurred noise, fixed) with a drone-like cross moving
// right and down by `shift` px and shift/2 px, plus fresh sensor noise.
cv::Mat Textured(int shift) {
  cv::RNG rng(5);
  cv::Mat wall(192, 320, CV_8UC1), img;
  rng.fill(wall, cv::RNG::UNIFORM, 40, 160);
  cv::GaussianBlur(wall, img, {0, 0}, 1);
  const cv::Point c(100 + shift, 90 + shift / 2);
  cv::line(img, c - cv::Point(15, 6), c + cv::Point(15, 6), cv::Scalar(20), 3);
  cv::line(img, c - cv::Point(15, -6), c + cv::Point(15, -6), cv::Scalar(20), 3);
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) cv::circle(img, c + cv::Point(15 * sx, 6 * sy), 4, cv::Scalar(230), -1);
  cv::Mat noise(192, 320, CV_8UC1), out;
  cv::RNG(shift + 1).fill(noise, cv::RNG::NORMAL, 0, 3);
  cv::add(img, noise, out);
  return out;
}

TEST(TrackerTest, FollowsABoxBetweenDetectorImages) {
  TrackSet tracks(TrackerOptions{});
  // A box smaller than MOSSE's 32 px window: the tracker grows its window.
  const cv::Rect2d start(100 - 15, 90 - 6, 30, 12);
  tracks.Fuse(Textured(0), {{start, 0.9}});
  ASSERT_EQ(tracks.Boxes().size(), 1u);
  EXPECT_EQ(tracks.Boxes()[0].source, BoxSource::kDetector);
  for (int k = 1; k <= 3; ++k) {
    tracks.Update(Textured(2 * k));
    ASSERT_EQ(tracks.Boxes().size(), 1u) << "image " << k;
    const TrackedBox b = tracks.Boxes()[0];
    EXPECT_EQ(b.source, BoxSource::kTracker);
    EXPECT_NEAR(b.box.x, start.x + 2 * k, 1.01) << "image " << k;
    EXPECT_NEAR(b.box.y, start.y + k, 1.01) << "image " << k;
    EXPECT_EQ(b.box.width, start.width);  // the box keeps its size
  }
  // The next detector box re-seeds the same track.
  tracks.Fuse(Textured(6), {{cv::Rect2d(start.x + 6, start.y + 3, 30, 12), 0.9}});
  ASSERT_EQ(tracks.Boxes().size(), 1u);
  EXPECT_EQ(tracks.Boxes()[0].track_id, 1);
  EXPECT_EQ(tracks.counters().reseeded, 1u);
}

// The observer turns: the whole image moves by 24 px right and 12 px down,
// beyond MOSSE's search. The ego-rotation's pixel motion, given to Update,
// centres the search there and the track follows.
TEST(TrackerTest, EgoRotationMovesTheSearchWindow) {
  const cv::Rect2d start(100 - 15, 90 - 6, 30, 12);
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 24, 0, 1, 12);
  cv::Mat moved;
  cv::warpAffine(Textured(0), moved, shift, {320, 192}, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const cv::Matx33d ego(1, 0, 24, 0, 1, 12, 0, 0, 1);
  TrackSet tracks(TrackerOptions{});
  tracks.Fuse(Textured(0), {{start, 0.9}});
  tracks.Update(moved, ego);
  ASSERT_EQ(tracks.Boxes().size(), 1u);
  EXPECT_EQ(tracks.lost_in_last_update(), 0u);  // MOSSE found its peak
  EXPECT_NEAR(tracks.Boxes()[0].box.x, start.x + 24, 1.01);
  EXPECT_NEAR(tracks.Boxes()[0].box.y, start.y + 12, 1.01);
  // A second image, moved the same again: still followed.
  cv::Mat moved2;
  cv::warpAffine(moved, moved2, shift, {320, 192}, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  tracks.Update(moved2, ego);
  EXPECT_EQ(tracks.lost_in_last_update(), 0u);
  EXPECT_NEAR(tracks.Boxes()[0].box.x, start.x + 48, 1.01);
  EXPECT_NEAR(tracks.Boxes()[0].box.y, start.y + 24, 1.01);
}

// Where the target is gone (flat grey), MOSSE finds no peak: the track is
// counted lost on that image and its box takes the prediction.
TEST(TrackerTest, CountsALostPeak) {
  TrackSet tracks(TrackerOptions{});
  const cv::Rect2d start(100 - 15, 90 - 6, 30, 12);
  tracks.Fuse(Textured(0), {{start, 0.9}});
  tracks.Update(cv::Mat(192, 320, CV_8UC1, cv::Scalar(128)));
  EXPECT_EQ(tracks.lost_in_last_update(), 1u);
  EXPECT_EQ(tracks.counters().lost, 1u);
  EXPECT_NEAR(tracks.Boxes()[0].box.x, start.x, 1e-9);  // no velocity yet
}

// A box below start_score re-seeds an existing track but starts none.
TEST(TrackerTest, LowScoreBoxesReseedButDoNotStart) {
  TrackerOptions opts;
  opts.start_score = 0.5;
  TrackSet tracks(opts);
  const cv::Rect2d box(85, 84, 30, 12);
  tracks.Fuse(Textured(0), {{box, 0.35}});
  EXPECT_EQ(tracks.size(), 0u);
  tracks.Fuse(Textured(0), {{box, 0.6}});
  ASSERT_EQ(tracks.size(), 1u);
  tracks.Update(Textured(2));
  tracks.Fuse(Textured(2), {{cv::Rect2d(87, 85, 30, 12), 0.35}});
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks.counters().reseeded, 1u);
  EXPECT_EQ(tracks.Boxes()[0].source, BoxSource::kDetector);
}

// A weak box (below start_score) starts a track only after confirm_runs
// detector runs in a row put one at the same place.
TEST(TrackerTest, WeakBoxesInARowStartATrack) {
  TrackerOptions opts;
  opts.start_score = 0.5;
  opts.confirm_runs = 3;
  TrackSet tracks(opts);
  const cv::Rect2d box(85, 84, 30, 12), moved(86, 84, 30, 12), elsewhere(200, 40, 30, 12);
  tracks.Fuse(Textured(0), {{box, 0.4}});
  tracks.Fuse(Textured(0), {{elsewhere, 0.4}});  // the row is broken
  tracks.Fuse(Textured(0), {{box, 0.4}});
  tracks.Fuse(Textured(0), {{moved, 0.4}});
  EXPECT_EQ(tracks.size(), 0u);
  tracks.Fuse(Textured(0), {{box, 0.4}});
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks.counters().confirmed, 1u);
  EXPECT_EQ(tracks.Boxes()[0].box, box);
}

// A box below reseed_score keeps its track alive but does not move it.
TEST(TrackerTest, WeakBoxesKeepATrackWithoutReseeding) {
  TrackerOptions opts;
  opts.max_images_without_detection = 3;
  opts.reseed_score = 0.3;
  TrackSet tracks(opts);
  const cv::Rect2d box(80, 80, 40, 20);
  tracks.Fuse(Textured(0), {{box, 0.9}});
  for (int run = 0; run < 3; ++run) {
    for (int k = 0; k < 3; ++k) tracks.Update(Textured(0));
    tracks.Fuse(Textured(0), {{cv::Rect2d(83, 82, 40, 20), 0.2}});
  }
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks.counters().kept_alive, 3u);
  EXPECT_EQ(tracks.counters().reseeded, 0u);
  EXPECT_NEAR(tracks.Boxes()[0].box.x, box.x, 1.0);
  EXPECT_EQ(tracks.Boxes()[0].source, BoxSource::kTracker);
}

// A near drone gets a box of the whole and one of a part: the part's track
// (the younger) ends. ContainedShare is over the smaller box.
TEST(TrackerTest, TrackInsideAnotherIsADuplicate) {
  EXPECT_NEAR(ContainedShare(cv::Rect2d(0, 0, 10, 10), cv::Rect2d(5, 0, 10, 20)), 0.5, 1e-12);
  TrackSet tracks(TrackerOptions{});
  const cv::Rect2d whole(60, 70, 64, 30), part(90, 78, 30, 16);  // IoU 0.25, inside
  ASSERT_LT(Iou(whole, part), TrackerOptions{}.duplicate_iou);
  tracks.Fuse(Textured(0), {{whole, 0.9}, {part, 0.8}});
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks.Boxes()[0].box, whole);
  EXPECT_EQ(tracks.counters().duplicates, 1u);
}

// The detector's schedule: every N-th image; with redetect_on_lost_after,
// also on an image where a track lost MOSSE's peak, not sooner than that.
TEST(SchedulingTest, FailedUpdateTriggersTheDetector) {
  TrackerOptions o;
  o.detect_every_n = 4;
  EXPECT_TRUE(DetectorDue(8, 4, 0, o));
  EXPECT_FALSE(DetectorDue(9, 1, 1, o));  // off by default
  o.redetect_on_lost_after = 2;
  EXPECT_FALSE(DetectorDue(9, 1, 0, o));  // no track lost
  EXPECT_FALSE(DetectorDue(9, 1, 1, o));  // too soon after the last run
  EXPECT_TRUE(DetectorDue(10, 2, 1, o));
  EXPECT_TRUE(DetectorDue(11, 3, 2, o));
}

TEST(TrackerTest, TrackWithoutDetectionsEnds) {
  TrackerOptions opts;
  opts.max_images_without_detection = 3;
  TrackSet tracks(opts);
  tracks.Fuse(Textured(0), {{cv::Rect2d(80, 80, 40, 20), 0.9}});
  for (int k = 0; k < 4; ++k) tracks.Update(Textured(0));
  tracks.Fuse(Textured(0), {});
  EXPECT_EQ(tracks.size(), 0u);
  EXPECT_EQ(tracks.counters().ended, 1u);
}

TEST(BackProjectTest, CentreAndCovariance) {
  const StereoCamera cam = TestCamera();
  Eigen::Vector3d p;
  Eigen::Matrix3d cov;
  BackProject(cam.camera.cx + cam.camera.fx * 0.5, cam.camera.cy, 2.0, 2.0, 0.1, cam.camera, &p,
              &cov);
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
  EXPECT_NEAR(p.z(), 2.0, 1e-12);
  EXPECT_NEAR(cov(2, 2), 0.01, 1e-12);
  EXPECT_NEAR(cov(1, 1), std::pow(2.0 * 2.0 / cam.camera.fy, 2), 1e-12);
}

TEST(DetectorTest, MissingModelNamesTheFile) {
  DetectorOptions o;
  o.model_path = "/nonexistent/drone.onnx";
  try {
    DroneDetector d(o);
    FAIL() << "no error";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/drone.onnx"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos);
  }
}

TEST(DetectorTest, CorruptModelNamesTheFile) {
  const std::string path = ::testing::TempDir() + "/corrupt_model.onnx";
  {
    std::ofstream f(path);
    f << "this is not an ONNX protobuf\n";
  }
  try {
    DroneDetector d({path});
    FAIL() << "no error";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(FrontendTest, WrongDepthTypeOrSizeIsAClearError) {
  FrontendOptions opts;
  opts.detector.model_path = DefaultModel();
  Frontend fe(opts, TestCamera());
  const cv::Mat color(192, 320, CV_8UC3, cv::Scalar::all(100));
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  auto message = [&](const cv::Mat& c, const cv::Mat& d) {
    try {
      fe.Process(c, d, q);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(color, cv::Mat(192, 320, CV_32FC1)).find("depth image is 320x192 CV_32F"),
            std::string::npos);
  EXPECT_NE(message(color, cv::Mat(100, 320, CV_16UC1)).find("depth image"), std::string::npos);
  EXPECT_NE(message(cv::Mat(), cv::Mat(192, 320, CV_16UC1)).find("colour image"),
            std::string::npos);
  EXPECT_EQ(message(color, cv::Mat(192, 320, CV_16UC1, cv::Scalar(0))), "");
}

}  // namespace
}  // namespace swarmfuse::frontend
