// The depth of a box, robust to background pixels (the arms are thin, so the
// box centre may see the wall behind): the near-mode of the valid depths in
// a central window. See DepthOptions for the rule.
#ifndef SWARMFUSE_FRONTEND_DEPTH_H_
#define SWARMFUSE_FRONTEND_DEPTH_H_

#include <opencv2/core.hpp>
#include <vector>

#include "frontend/options.h"

namespace swarmfuse::frontend {

struct BoxDepth {
  bool valid = false;  // false: no valid pixel cluster (holes, out of range)
  double z_m = 0.0;    // along the optical axis, of the drone's visible surface
  int window_px = 0;   // pixels in the window
  int valid_px = 0;    // of which had a depth
  int cluster_px = 0;  // of which formed the chosen cluster
};

// σ_z of the stereo model at depth z.
double StereoDepthStd(const StereoCamera& cam, double z_m);

// `depth_mm`: CV_16UC1, millimetres, 0 = no depth. `scratch` is reused.
BoxDepth ReadBoxDepth(const cv::Mat& depth_mm, const cv::Rect2d& box, const StereoCamera& cam,
                      const DepthOptions& opts, std::vector<float>* scratch);

}  // namespace swarmfuse::frontend

#endif  // SWARMFUSE_FRONTEND_DEPTH_H_
