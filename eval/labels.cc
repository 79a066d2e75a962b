#include "eval/labels.h"

#include <cmath>
#include <map>
#include <optional>
#include <tuple>

namespace swarmfuse::eval {
namespace {

using TruthKey = std::tuple<int64_t, DroneId, int>;  // µs, observer, track

TruthKey KeyOf(Time t, DroneId observer, int track) {
  return {std::llround(t * 1e6), observer, track};
}

}  // namespace

LabelScore ScoreLabels(const std::vector<DetectionLabel>& labels,
                       const std::vector<DetectionTruth>& truth, double from_t) {
  std::map<TruthKey, DroneId> drawn;
  for (const DetectionTruth& d : truth) drawn[KeyOf(d.t, d.observer, d.track_id)] = d.drone;
  LabelScore s;
  // The start of the open wrong episode of each (estimator, observer, track).
  std::map<std::tuple<DroneId, DroneId, int>, std::optional<Time>> open;
  for (const DetectionLabel& l : labels) {
    if (l.t < from_t) continue;
    const auto it = drawn.find(KeyOf(l.t, l.observer, l.track_id));
    if (it == drawn.end()) {
      ++s.without_truth;
      continue;
    }
    const DroneId truth_drone = it->second;
    if (l.label == kAnonymousDrone) {
      ++(truth_drone == kAnonymousDrone ? s.refused_clutter : s.refused_drone);
      continue;
    }
    if (truth_drone == kAnonymousDrone) {
      ++s.clutter_labelled;
      continue;
    }
    ++s.labelled;
    std::optional<Time>& episode = open[{l.estimator, l.observer, l.track_id}];
    if (l.label != truth_drone) {
      ++s.wrong;
      if (!episode) {
        episode = l.t;
        ++s.wrong_episodes;
      }
    } else if (episode) {
      ++s.corrected_episodes;
      s.correction_s.push_back(l.t - *episode);
      episode.reset();
    }
  }
  return s;
}

}  // namespace swarmfuse::eval
