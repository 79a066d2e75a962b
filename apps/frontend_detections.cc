#include "apps/frontend_detections.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "apps/frontend_scoring.h"
#include "frontend/frontend.h"
#include "render/flight_camera.h"
#include "sim/detection_model.h"

namespace swarmfuse::apps {
namespace {

namespace fs = std::filesystem;

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void SaveImage(const fs::path& dir, size_t frame, const cv::Mat& color,
               const std::vector<frontend::FrontendDetection>& dets) {
  cv::Mat img = color.clone();
  for (const frontend::FrontendDetection& d : dets) {
    const cv::Scalar c = d.source == frontend::BoxSource::kDetector ? cv::Scalar(0, 255, 0)
                                                                    : cv::Scalar(0, 200, 255);
    cv::rectangle(img, d.box, c, 1);
    cv::putText(img, std::to_string(d.track_id), d.box.tl() + cv::Point2d(1, -2),
                cv::FONT_HERSHEY_PLAIN, 0.8, c);
  }
  const fs::path path = dir / fmt::format("{:06d}.png", frame);
  if (!cv::imwrite(path.string(), img)) {
    throw std::runtime_error(path.string() + ": cannot write the image");
  }
}

Detection ToLogDetection(Time t, DroneId observer, const frontend::FrontendDetection& f) {
  Detection d;
  d.t = t;
  d.observer = observer;
  d.target = kAnonymousDrone;
  d.p = f.p;
  d.cov = f.cov;
  d.bbox = BoundingBox{f.box.x, f.box.y, f.box.width, f.box.height};
  d.track_id = f.track_id;
  return d;
}

}  // namespace

frontend::StereoCamera FrontendCamera(const sim::DetectionOptions& det, const CameraModel& cam) {
  frontend::StereoCamera sc;
  sc.camera = cam;
  sc.baseline_m = det.baseline_m;
  sc.disparity_std_px = det.disparity_std_px;
  sc.depth_focal_px = det.focal_px;
  return sc;
}

frontend::FrontendOptions FrontendOptionsFor(const sim::DetectionOptions& det,
                                             const std::string& model) {
  frontend::FrontendOptions opts;
  opts.detector.model_path = model;
  opts.outlier.drone_width_m = det.drone_width_m;
  return opts;
}

FrontendSimStats DetectWithFrontend(const sim::Scenario& scenario, uint64_t seed,
                                    const FrontendSimOptions& options, SwarmLog* log,
                                    const sim::ProgressCallback& progress) {
  render::FlightCamera cam(scenario, seed, {});
  const sim::DetectionOptions& det = scenario.sensors.detection;
  const frontend::StereoCamera sc = FrontendCamera(det, cam.camera());
  const frontend::FrontendOptions fo = FrontendOptionsFor(det, options.model);
  const std::vector<DroneId>& ids = cam.ids();
  std::vector<std::unique_ptr<frontend::Frontend>> fes;
  for (size_t i = 0; i < ids.size(); ++i)
    fes.push_back(std::make_unique<frontend::Frontend>(fo, sc));
  std::vector<fs::path> image_dirs;
  for (DroneId id : ids) {
    if (options.save_images_dir.empty()) break;
    image_dirs.push_back(fs::path(options.save_images_dir) / fmt::format("drone_{}", id));
    fs::create_directories(image_dirs.back());
  }
  Time t_end = 0.0;
  for (const VioSample& v : log->vio) t_end = std::max(t_end, v.t);

  log->detections.clear();
  log->detection_truth.clear();
  FrontendSimStats st;
  const size_t frames = cam.Frames();
  render::RenderedImage img;
  for (size_t k = 0; k < frames && cam.Time(k) <= t_end + 1e-9; ++k) {
    const Time t = cam.Time(k);
    const std::vector<render::DronePose> poses = cam.Poses(k);
    for (size_t i = 0; i < ids.size(); ++i) {
      auto t0 = std::chrono::steady_clock::now();
      cam.Render(k, i, poses, &img);
      st.render_s += SecondsSince(t0);
      t0 = std::chrono::steady_clock::now();
      const std::vector<frontend::FrontendDetection> dets =
          fes[i]->Process(img.color, img.depth, poses[i].q);
      st.frontend_s += SecondsSince(t0);
      std::vector<DroneId> drawn_in(dets.size(), kAnonymousDrone);
      for (const auto& [b, d] : MatchTrueBoxes(img.boxes, dets, options.truth_iou)) {
        drawn_in[d] = ids[img.boxes[b].drone];
      }
      for (size_t d = 0; d < dets.size(); ++d) {
        log->detections.push_back(ToLogDetection(t, ids[i], dets[d]));
        const DroneId drawn = drawn_in[d];
        log->detection_truth.push_back({t, ids[i], dets[d].track_id, drawn});
        st.clutter += drawn == kAnonymousDrone;
      }
      if (!image_dirs.empty()) SaveImage(image_dirs[i], k, img.color, dets);
      ++st.images;
    }
    if (progress) progress(static_cast<double>(k + 1) / frames);
  }
  for (const auto& fe : fes) {
    st.outliers_rejected += fe->counters().outliers_rejected;
    st.no_depth += fe->counters().no_depth;
  }
  st.detections = log->detections.size();
  // The boxes are in the rendered camera's pixels.
  CameraModel c = cam.camera();
  if (log->meta.camera) {
    c.p_body_camera = log->meta.camera->p_body_camera;
    c.q_body_camera = log->meta.camera->q_body_camera;
  }
  log->meta.camera = c;
  return st;
}

SwarmLog SimulateScenarioLog(const sim::Scenario& scenario, uint64_t seed,
                             const FrontendSimOptions& options,
                             const sim::ProgressCallback& progress, FrontendSimStats* stats) {
  const bool frontend = scenario.sensors.detection.enabled &&
                        scenario.sensors.detection.source == sim::DetectionSource::kFrontend;
  // The sensors take a tenth of the time, the images the rest.
  const double sim_share = frontend ? 0.1 : 1.0;
  SwarmLog log = sim::Simulate(scenario, seed, [&](double f) {
    if (progress) progress(sim_share * f);
  });
  if (!frontend) return log;
  const FrontendSimStats st = DetectWithFrontend(scenario, seed, options, &log, [&](double f) {
    if (progress) progress(sim_share + (1.0 - sim_share) * f);
  });
  if (stats) *stats = st;
  return log;
}

}  // namespace swarmfuse::apps
