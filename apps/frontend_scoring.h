// Scoring of the visual frontend against the renderer's truth (`swarmfuse
// frontend-eval`, docs/frontend.md).
#ifndef SWARMFUSE_APPS_FRONTEND_SCORING_H_
#define SWARMFUSE_APPS_FRONTEND_SCORING_H_

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "frontend/frontend.h"
#include "render/renderer.h"

namespace swarmfuse::apps {

struct FrontendScoreOptions {
  double match_iou = 0.5;
  double min_box_px = 20.0;  // box width
  double min_range_m = 0.5, max_range_m = 5.0;
  double min_visible = 0.5;       // of the model's vertices
  double min_inside_share = 0.5;  // of the box's area inside the image
};

// One detection matched to a drone, for the error statistics.
struct MatchedDetection {
  double distance_m = 0.0;     // true, camera to drone
  double error_m = 0.0;        // |p - p_true| in the yaw-aligned body frame
  double depth_error_m = 0.0;  // camera z, estimated - true
  bool scored = false;         // of a scored box (counts for precision / recall)
};

struct FrontendScore {
  size_t true_positives = 0, false_positives = 0, false_negatives = 0;
  std::vector<MatchedDetection> matches;
  // Per range bin [k, k+1) m, k = 0..5, of scored boxes: found, total.
  size_t bin_found[6] = {}, bin_total[6] = {};
};

// Detections matched to true boxes: greedy by IoU (highest first),
// one-to-one, at least min_iou, among boxes of visible drones; the
// (box, detection) index pairs in the order matched.
std::vector<std::pair<size_t, size_t>> MatchTrueBoxes(
    const std::vector<render::TrueBox>& boxes, const std::vector<frontend::FrontendDetection>& dets,
    double min_iou);

// Scores one image. A scored box is a drone 0.5–5 m away, at least 20 px
// wide, mostly visible and inside the image; other drones are "ignore":
// a detection on them counts neither way. A detection matching nothing is a
// false positive if it is at least min_box_px wide. `p_true_ya[b]` is
// boxes[b]'s drone in the observer's yaw-aligned body frame.
void ScoreImage(const std::vector<render::TrueBox>& boxes,
                const std::vector<Eigen::Vector3d>& p_true_ya,
                const std::vector<frontend::FrontendDetection>& dets,
                const FrontendScoreOptions& opts, FrontendScore* score);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_FRONTEND_SCORING_H_
