#include "frontend/frontend.h"

#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "core/pose4.h"

namespace swarmfuse::frontend {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string Shape(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " " + cv::typeToString(m.type());
}

}  // namespace

bool DetectorDue(size_t image_index, int images_since_detection, size_t tracks_lost,
                 const TrackerOptions& o) {
  if (image_index % o.detect_every_n == 0) return true;
  // A track whose MOSSE lost its peak: detect again, not too often.
  return o.redetect_on_lost_after > 0 && tracks_lost > 0 &&
         images_since_detection >= o.redetect_on_lost_after;
}

namespace {

bool CutByBorder(const cv::Rect2d& box, const CameraModel& cam) {
  return box.x <= 0.5 || box.y <= 0.5 || box.x + box.width >= cam.width - 1.5 ||
         box.y + box.height >= cam.height - 1.5;
}

}  // namespace

bool BoxSizePlausible(const cv::Rect2d& box, double z_m, const CameraModel& cam,
                      const OutlierOptions& opts) {
  const double width_m = box.width * z_m / cam.fx;
  // Between the side view (width) and the diagonal view (√2·width).
  const double expected = 0.5 * (1.0 + std::sqrt(2.0)) * opts.drone_width_m;
  const double ratio = width_m / expected;
  if (ratio > opts.max_size_ratio) return false;
  return CutByBorder(box, cam) || ratio >= 1.0 / opts.max_size_ratio;
}

cv::Rect2d GrowNarrowBox(const cv::Rect2d& box, double z_m, const CameraModel& cam,
                         const OutlierOptions& opts) {
  const double width_m = box.width * z_m / cam.fx;
  if (!opts.grow_narrow_boxes || width_m >= opts.drone_width_m ||
      width_m * opts.max_size_ratio < opts.drone_width_m || CutByBorder(box, cam)) {
    return box;
  }
  const double s = opts.drone_width_m / width_m;
  const double cx = box.x + 0.5 * box.width, cy = box.y + 0.5 * box.height;
  return {cx - 0.5 * s * box.width, cy - 0.5 * s * box.height, s * box.width, s * box.height};
}

void BackProject(double u, double v, double z, double pixel_std, double depth_std,
                 const CameraModel& cam, Eigen::Vector3d* p, Eigen::Matrix3d* cov) {
  const double x = (u - cam.cx) / cam.fx, y = (v - cam.cy) / cam.fy;
  *p = Eigen::Vector3d(x * z, y * z, z);
  // First-order propagation of (u, v, z) noise.
  Eigen::Matrix3d J;
  J << z / cam.fx, 0, x, 0, z / cam.fy, y, 0, 0, 1;
  const Eigen::Vector3d var(pixel_std * pixel_std, pixel_std * pixel_std, depth_std * depth_std);
  *cov = J * var.asDiagonal() * J.transpose();
}

Frontend::Frontend(const FrontendOptions& opts, const StereoCamera& camera)
    : opts_(opts), cam_(camera), detector_(opts.detector), tracks_(opts.tracker) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("FrontendOptions: " + what);
  };
  require(opts.tracker.detect_every_n >= 1, "tracker.detect_every_n must be >= 1");
  require(opts.tracker.fuse_iou > 0.0 && opts.tracker.fuse_iou <= 1.0,
          "tracker.fuse_iou must be in (0, 1]");
  require(opts.depth.window_fraction > 0.0 && opts.depth.window_fraction <= 1.0,
          "depth.window_fraction must be in (0, 1]");
  require(opts.outlier.max_size_ratio > 1.0, "outlier.max_size_ratio must be > 1");
  require(opts.pixel_std_px > 0.0, "pixel_std_px must be > 0");
  require(camera.camera.width > 0 && camera.camera.height > 0 && camera.camera.fx > 0 &&
              camera.camera.fy > 0,
          "the camera needs positive width, height, fx, fy");
}

std::vector<FrontendDetection> Frontend::Process(const cv::Mat& color, const cv::Mat& depth_mm,
                                                 const Eigen::Quaterniond& q_world_body) {
  const CameraModel& c = cam_.camera;
  if (color.type() != CV_8UC3 || color.cols != c.width || color.rows != c.height) {
    throw std::invalid_argument("colour image is " + Shape(color) + ", expected " +
                                std::to_string(c.width) + "x" + std::to_string(c.height) +
                                " CV_8UC3");
  }
  if (depth_mm.type() != CV_16UC1 || depth_mm.cols != c.width || depth_mm.rows != c.height) {
    throw std::invalid_argument("depth image is " + Shape(depth_mm) + ", expected " +
                                std::to_string(c.width) + "x" + std::to_string(c.height) +
                                " CV_16UC1 (16-bit millimetres)");
  }
  const auto t0 = std::chrono::steady_clock::now();
  timing_ = FrontendTiming();
  cv::cvtColor(color, gray_, cv::COLOR_BGR2GRAY);
  const Eigen::Matrix3d R_world_cam =
      q_world_body.toRotationMatrix() * c.q_body_camera.toRotationMatrix();
  tracks_.Update(gray_, EgoMotion(R_world_cam));
  R_world_cam_prev_ = R_world_cam;
  timing_.tracker_ms = MsSince(t0);
  if (DetectorDue(counters_.images, images_since_detection_ + 1, tracks_.lost_in_last_update(),
                  opts_.tracker)) {
    const auto t1 = std::chrono::steady_clock::now();
    const std::vector<ScoredBox> boxes = detector_.Detect(color);
    timing_.detector_ms = MsSince(t1);
    const auto t2 = std::chrono::steady_clock::now();
    tracks_.Fuse(gray_, boxes);
    timing_.tracker_ms += MsSince(t2);
    ++counters_.detector_runs;
    counters_.detector_boxes += boxes.size();
    images_since_detection_ = 0;
  } else {
    ++images_since_detection_;
  }
  ++counters_.images;
  const Eigen::Matrix3d R_ya_body = YawAlignedFromBody(q_world_body);
  const Eigen::Matrix3d R_ya_cam = R_ya_body * c.q_body_camera.toRotationMatrix();
  std::vector<FrontendDetection> out;
  for (const TrackedBox& t : tracks_.Boxes()) {
    FrontendDetection d;
    if (ToDetection(t, depth_mm, R_ya_cam, R_ya_body, &d)) out.push_back(d);
  }
  counters_.detections += out.size();
  timing_.total_ms = MsSince(t0);
  return out;
}

cv::Matx33d Frontend::EgoMotion(const Eigen::Matrix3d& R_world_cam) const {
  if (!opts_.tracker.predict_ego_rotation || counters_.images == 0) return cv::Matx33d::eye();
  // A distant point's direction is fixed in the world: d_now = R_now^T R_prev d_prev.
  const CameraModel& c = cam_.camera;
  Eigen::Matrix3d K;
  K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  const Eigen::Matrix3d H = K * R_world_cam.transpose() * R_world_cam_prev_ * K.inverse();
  cv::Matx33d out;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) out(r, k) = H(r, k);
  return out;
}

bool Frontend::ToDetection(const TrackedBox& t, const cv::Mat& depth_mm,
                           const Eigen::Matrix3d& R_ya_cam, const Eigen::Matrix3d& R_ya_body,
                           FrontendDetection* out) {
  ++counters_.boxes;
  const BoxDepth bd = ReadBoxDepth(depth_mm, t.box, cam_, opts_.depth, &scratch_);
  if (!bd.valid) {
    ++counters_.no_depth;
    return false;
  }
  const CameraModel& c = cam_.camera;
  const cv::Rect2d box = GrowNarrowBox(t.box, bd.z_m, c, opts_.outlier);
  if (!BoxSizePlausible(box, bd.z_m, c, opts_.outlier)) {
    ++counters_.outliers_rejected;
    return false;
  }
  const double z = bd.z_m + opts_.depth.surface_to_centre_m;
  // Boxes are in pixel-index coordinates (pixel i centred at u = i), as cx.
  const double u = t.box.x + 0.5 * t.box.width, v = t.box.y + 0.5 * t.box.height;
  Eigen::Matrix3d cov_c;
  BackProject(u, v, z, opts_.pixel_std_px, StereoDepthStd(cam_, z), c, &out->p_camera, &cov_c);
  out->track_id = t.track_id;
  out->box = box;
  out->source = t.source;
  out->depth_m = bd.z_m;
  out->p = R_ya_body * c.p_body_camera + R_ya_cam * out->p_camera +
           Eigen::Vector3d(0.0, 0.0, opts_.depth.body_above_box_centre_m);
  out->cov = R_ya_cam * cov_c * R_ya_cam.transpose();
  return true;
}

}  // namespace swarmfuse::frontend
