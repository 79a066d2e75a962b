#include "apps/frontend_scoring.h"

#include <algorithm>
#include <tuple>

namespace swarmfuse::apps {
namespace {

bool Scored(const render::TrueBox& b, const FrontendScoreOptions& o) {
  return b.distance_m >= o.min_range_m && b.distance_m <= o.max_range_m &&
         b.box.width >= o.min_box_px && b.visible_fraction >= o.min_visible &&
         b.box.area() >= o.min_inside_share * b.unclipped_area_px;
}

}  // namespace

std::vector<std::pair<size_t, size_t>> MatchTrueBoxes(
    const std::vector<render::TrueBox>& boxes, const std::vector<frontend::FrontendDetection>& dets,
    double min_iou) {
  std::vector<std::tuple<double, size_t, size_t>> pairs;
  for (size_t b = 0; b < boxes.size(); ++b) {
    if (boxes[b].visible_fraction <= 0.0) continue;
    for (size_t d = 0; d < dets.size(); ++d) {
      const double iou = frontend::Iou(boxes[b].box, dets[d].box);
      if (iou >= min_iou) pairs.emplace_back(iou, b, d);
    }
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const auto& x, const auto& y) { return std::get<0>(x) > std::get<0>(y); });
  std::vector<bool> box_used(boxes.size(), false), det_used(dets.size(), false);
  std::vector<std::pair<size_t, size_t>> matched;
  for (const auto& [iou, b, d] : pairs) {
    if (box_used[b] || det_used[d]) continue;
    box_used[b] = det_used[d] = true;
    matched.emplace_back(b, d);
  }
  return matched;
}

void ScoreImage(const std::vector<render::TrueBox>& boxes,
                const std::vector<Eigen::Vector3d>& p_true_ya,
                const std::vector<frontend::FrontendDetection>& dets,
                const FrontendScoreOptions& opts, FrontendScore* score) {
  std::vector<bool> box_used(boxes.size(), false), det_used(dets.size(), false);
  for (const auto& [b, d] : MatchTrueBoxes(boxes, dets, opts.match_iou)) {
    box_used[b] = det_used[d] = true;
    MatchedDetection m;
    m.distance_m = boxes[b].distance_m;
    m.error_m = (dets[d].p - p_true_ya[b]).norm();
    m.depth_error_m = dets[d].p_camera.z() - boxes[b].p_camera.z();
    m.scored = Scored(boxes[b], opts);
    score->true_positives += m.scored;
    score->matches.push_back(m);
  }
  for (size_t b = 0; b < boxes.size(); ++b) {
    if (!Scored(boxes[b], opts)) continue;
    const size_t bin = std::min<size_t>(5, static_cast<size_t>(boxes[b].distance_m));
    ++score->bin_total[bin];
    score->bin_found[bin] += box_used[b];
    score->false_negatives += !box_used[b];
  }
  for (size_t d = 0; d < dets.size(); ++d) {
    score->false_positives += !det_used[d] && dets[d].box.width >= opts.min_box_px;
  }
}

}  // namespace swarmfuse::apps
