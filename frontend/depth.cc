#include "frontend/depth.h"

#include <algorithm>
#include <cmath>

namespace swarmfuse::frontend {

double StereoDepthStd(const StereoCamera& cam, double z_m) {
  return z_m * z_m * cam.disparity_std_px / (cam.depth_focal_px * cam.baseline_m);
}

BoxDepth ReadBoxDepth(const cv::Mat& depth_mm, const cv::Rect2d& box, const StereoCamera& cam,
                      const DepthOptions& opts, std::vector<float>* scratch) {
  BoxDepth out;
  const double cx = box.x + 0.5 * box.width, cy = box.y + 0.5 * box.height;
  const double hw = 0.5 * std::max<double>(opts.min_window_px, opts.window_fraction * box.width);
  const double hh = 0.5 * std::max<double>(opts.min_window_px, opts.window_fraction * box.height);
  const int c0 = std::max(0, static_cast<int>(std::lround(cx - hw)));
  const int c1 = std::min(depth_mm.cols - 1, static_cast<int>(std::lround(cx + hw)));
  const int r0 = std::max(0, static_cast<int>(std::lround(cy - hh)));
  const int r1 = std::min(depth_mm.rows - 1, static_cast<int>(std::lround(cy + hh)));
  std::vector<float>& z = *scratch;
  z.clear();
  for (int r = r0; r <= r1; ++r) {
    const uint16_t* row = depth_mm.ptr<uint16_t>(r);
    for (int c = c0; c <= c1; ++c) {
      ++out.window_px;
      if (row[c] > 0) z.push_back(row[c] * 1e-3f);
    }
  }
  out.valid_px = static_cast<int>(z.size());
  if (z.empty()) return out;
  std::sort(z.begin(), z.end());
  const size_t need = std::max<size_t>(
      opts.min_cluster_px, static_cast<size_t>(std::ceil(opts.min_cluster_share * z.size())));
  // Walk the clusters from near to far; the first big enough is the drone.
  size_t begin = 0;
  while (begin < z.size()) {
    size_t end = begin + 1;
    while (end < z.size()) {
      const double gap =
          std::max(opts.cluster_gap_m, opts.cluster_gap_sigmas * StereoDepthStd(cam, z[end - 1]));
      if (z[end] - z[end - 1] > gap) break;
      ++end;
    }
    if (end - begin >= need) {
      out.valid = true;
      out.cluster_px = static_cast<int>(end - begin);
      const size_t mid = begin + (end - begin) / 2;
      out.z_m = (end - begin) % 2 ? z[mid] : 0.5 * (z[mid - 1] + z[mid]);
      return out;
    }
    begin = end;
  }
  return out;
}

}  // namespace swarmfuse::frontend
