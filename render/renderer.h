// The synthetic camera of every drone: OSMesa (software OpenGL, headless)
// draws the room and the other drones, all as the same quadrotor model, with
// a real z-buffer; the colour image gets varying light, exposure and sensor
// noise, the depth image the stereo noise model and holes, and the renderer
// reports each drone's true box.
//
//   Renderer r(RenderOptions{}, camera, MakeRoom(lo, hi, {}, seed), seed);
//   r.Render(observer, poses, frame, &image);
#ifndef SWARMFUSE_RENDER_RENDERER_H_
#define SWARMFUSE_RENDER_RENDERER_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "core/swarm_log.h"
#include "render/mesh.h"

namespace swarmfuse::render {

struct RenderOptions {
  // Image size. The focal length is scaled from the full-size camera (f =
  // 430 px, 87° x 58°) so the fields of view stay; see ScaledCamera.
  int width = 320;
  QuadrotorShape drone;
  double near_m = 0.1, far_m = 40.0;
  // Stereo depth as the D435's full-size sensor measures it:
  // σ_z = z²·disparity_std_px / (depth_focal_px·baseline_m), per pixel.
  double depth_focal_px = 430.0;
  double baseline_m = 0.05;
  double disparity_std_px = 0.08;
  double depth_min_m = 0.2, depth_max_m = 10.0;  // outside: no depth (0)
  double hole_rate = 0.03;                       // random pixels with no depth
  // Colour: per-image light and exposure drawn in these ranges, then noise.
  double light_min = 0.5, light_max = 1.0;
  double exposure_min = 0.7, exposure_max = 1.3;
  double pixel_noise_std = 4.0;  // grey levels
  // llvmpipe rasterizer threads (LP_NUM_THREADS, unless already set); 0 =
  // Mesa's default (one per core).
  int gl_threads = 1;
};

// The full-size camera scaled to `width` pixels, square pixels, same fields
// of view (height rounded to a multiple of 16 for the detector's grid).
CameraModel ScaledCamera(const CameraModel& full, int width);

struct DronePose {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // world ← body
};

// A drone's true box in one image.
struct TrueBox {
  size_t drone = 0;                // index into the poses given to Render
  cv::Rect2d box;                  // projected model, clipped to the image, px
  double unclipped_area_px = 0.0;  // before clipping
  double distance_m = 0.0;         // camera to drone centre
  Eigen::Vector3d p_camera = Eigen::Vector3d::Zero();
  double visible_fraction = 0.0;  // of the model's vertices, not hidden by nearer things
};

struct RenderedImage {
  cv::Mat color;  // CV_8UC3, BGR
  cv::Mat depth;  // CV_16UC1, millimetres, 0 = no depth
  std::vector<TrueBox> boxes;
};

class Renderer {
 public:
  // Creates the OSMesa context; throws std::runtime_error if it cannot.
  Renderer(const RenderOptions& opts, const CameraModel& camera, Room room, uint64_t seed);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const CameraModel& camera() const { return camera_; }
  const RenderOptions& options() const { return opts_; }

  // The view of drone `observer` with every drone at `poses`. The noise of
  // an image depends only on (seed, observer, frame), so images can be
  // rendered in any order. `out`'s buffers are reused.
  void Render(size_t observer, const std::vector<DronePose>& poses, uint64_t frame,
              RenderedImage* out);

 private:
  struct Gl;
  void DrawScene(size_t observer, const std::vector<DronePose>& poses, double light,
                 uint64_t frame);
  void ComputeBoxes(size_t observer, const std::vector<DronePose>& poses, RenderedImage* out) const;
  void FinishColor(cv::RNG& rng, double exposure, RenderedImage* out);
  void FinishDepth(cv::RNG& rng, RenderedImage* out);
  Eigen::Isometry3d CameraFromWorld(const DronePose& observer) const;

  RenderOptions opts_;
  CameraModel camera_;
  Room room_;
  Mesh drone_;
  uint64_t seed_;
  std::unique_ptr<Gl> gl_;
  cv::Mat rgba_, zbuf_, metric_;
  cv::Mat color_noise_, depth_noise_, hole_draw_;  // noise banks
};

}  // namespace swarmfuse::render

#endif  // SWARMFUSE_RENDER_RENDERER_H_
