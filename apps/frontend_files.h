// The files of the visual frontend's commands (docs/frontend.md): camera.yaml
// (the `camera` section of meta.yaml, extended by the stereo depth figures),
// an image folder's images.csv, and the renderer's boxes.csv. Errors name the
// file, line and field (io::YamlError, io::LogError).
#ifndef SWARMFUSE_APPS_FRONTEND_FILES_H_
#define SWARMFUSE_APPS_FRONTEND_FILES_H_

#include <Eigen/Geometry>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/swarm_log.h"
#include "frontend/options.h"

namespace swarmfuse::apps {

using FrontendCameraFile = frontend::StereoCamera;

// Reads `camera:` with fx, fy, cx, cy, width, height, p_body_camera,
// q_body_camera (all required) and baseline_m, disparity_std_px,
// depth_focal_px (optional). Unknown fields are errors.
FrontendCameraFile ReadCameraYaml(const std::filesystem::path& path);
std::string CameraYamlText(const FrontendCameraFile& cam);

// One row of images.csv: an image's time, its colour and depth files
// (relative to the folder) and, optionally, the observer's attitude
// world ← body (for roll and pitch; identity when the columns are absent).
struct ImageRow {
  double t = 0.0;
  std::string color, depth;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  int line = 0;
};
std::vector<ImageRow> ReadImagesCsv(const std::filesystem::path& path);

// Reads a row's colour (8-bit, 3 channels) and depth (16-bit, one channel,
// millimetres) images under `dir`, both of the camera's size; otherwise
// std::runtime_error naming the file and what is wrong.
void LoadImagePair(const std::filesystem::path& dir, const ImageRow& row, const CameraModel& cam,
                   cv::Mat* color, cv::Mat* depth);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_FRONTEND_FILES_H_
