#include "render/flight_camera.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "sim/detection_model.h"

namespace swarmfuse::render {

FlightCamera::FlightCamera(const sim::Scenario& scenario, uint64_t seed,
                           const FlightCameraOptions& opts)
    : flight_(sim::PlanFlight(scenario)),
      rate_hz_(scenario.sensors.detection.rate_hz),
      seed_(seed) {
  const sim::DetectionOptions& det = scenario.sensors.detection;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (size_t i = 0; i < flight_.size(); ++i) {
    for (double t = 0.0; t <= flight_.duration(); t += 0.25) {
      const Eigen::Vector3d p = flight_.position(i).Position(std::min(t, flight_.duration()));
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  lo_ = lo;
  hi_ = hi;
  RenderOptions ro = opts.render;
  ro.depth_focal_px = det.focal_px;  // the stereo pair is the full-size sensor
  ro.baseline_m = det.baseline_m;
  ro.disparity_std_px = det.disparity_std_px;
  ro.drone.width_m = det.drone_width_m;
  ro.drone.height_m = det.drone_height_m;
  const CameraModel cam = ScaledCamera(sim::MakeCamera(det), ro.width);
  renderer_ = std::make_unique<Renderer>(ro, cam, MakeRoom(lo, hi, opts.room, seed), seed);
}

size_t FlightCamera::Frames(double max_duration_s) const {
  double d = flight_.duration();
  if (max_duration_s > 0.0) d = std::min(d, max_duration_s);
  return static_cast<size_t>(std::floor(d * rate_hz_ + 1e-9)) + 1;
}

std::vector<DronePose> FlightCamera::Poses(size_t frame) const {
  std::vector<DronePose> poses(flight_.size());
  const double t = std::min(Time(frame), flight_.duration());
  for (size_t i = 0; i < flight_.size(); ++i) {
    const sim::DroneState s = flight_.State(i, t);
    poses[i].p = s.p;
    poses[i].q = s.q;
  }
  return poses;
}

std::vector<DronePose> FlightCamera::RandomPoses(size_t frame, size_t observer) const {
  cv::RNG rng((seed_ * 0x9e3779b97f4a7c15ULL) ^ (frame * 0x100000001b3ULL + 77));
  const size_t n = flight_.size();
  std::vector<DronePose> poses(n);
  // The volume grown by a metre sideways, so drones are seen at all ranges.
  const Eigen::Vector3d lo = lo_ - Eigen::Vector3d(1.0, 1.0, 0.0),
                        hi = hi_ + Eigen::Vector3d(1.0, 1.0, 0.3);
  for (size_t i = 0; i < n; ++i) {
    for (int tries = 0; tries < 100; ++tries) {
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) p[a] = rng.uniform(lo[a], std::max(lo[a] + 1e-3, hi[a]));
      bool clear = true;
      for (size_t j = 0; j < i; ++j) clear = clear && (poses[j].p - p).norm() > 0.6;
      poses[i].p = p;
      if (clear) break;
    }
    const double r = 0.26;  // 15°
    poses[i].q = Eigen::AngleAxisd(rng.uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ()) *
                 Eigen::AngleAxisd(rng.uniform(-r, r), Eigen::Vector3d::UnitY()) *
                 Eigen::AngleAxisd(rng.uniform(-r, r), Eigen::Vector3d::UnitX());
  }
  if (n > 1) {
    size_t target = static_cast<size_t>(rng.uniform(0, static_cast<int>(n - 1)));
    if (target >= observer) ++target;
    const Eigen::Vector3d d = poses[target].p - poses[observer].p;
    const double yaw = std::atan2(d.y(), d.x()) + rng.uniform(-0.7, 0.7);
    const double r = 0.26;
    poses[observer].q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(rng.uniform(-r, r), Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(rng.uniform(-r, r), Eigen::Vector3d::UnitX());
  }
  return poses;
}

void FlightCamera::Render(size_t frame, size_t observer, const std::vector<DronePose>& poses,
                          RenderedImage* out) {
  renderer_->Render(observer, poses, frame, out);
}

}  // namespace swarmfuse::render
