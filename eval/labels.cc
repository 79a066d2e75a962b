#include "eval/labels.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <tuple>

#include "eval/statistics.h"

namespace swarmfuse::eval {

DetectionTruthIndex::DetectionTruthIndex(const std::vector<DetectionTruth>& truth) {
  for (const DetectionTruth& d : truth) drawn_[KeyOf(d.t, d.observer, d.track_id)] = d.drone;
}

DetectionTruthIndex::Key DetectionTruthIndex::KeyOf(Time t, DroneId observer, int track_id) {
  return {std::llround(t * 1e6), observer, track_id};
}

std::optional<DroneId> DetectionTruthIndex::Drawn(Time t, DroneId observer, int track_id) const {
  const auto it = drawn_.find(KeyOf(t, observer, track_id));
  if (it == drawn_.end()) return std::nullopt;
  return it->second;
}

LabelScore ScoreLabels(const std::vector<DetectionLabel>& labels,
                       const std::vector<DetectionTruth>& truth, double from_t) {
  const DetectionTruthIndex drawn(truth);
  LabelScore s;
  // The start of the open wrong episode of each (estimator, observer, track).
  std::map<std::tuple<DroneId, DroneId, int>, std::optional<Time>> open;
  for (const DetectionLabel& l : labels) {
    if (l.t < from_t) continue;
    const std::optional<DroneId> truth_drone_or = drawn.Drawn(l.t, l.observer, l.track_id);
    if (!truth_drone_or) {
      ++s.without_truth;
      continue;
    }
    const DroneId truth_drone = *truth_drone_or;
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

std::string FormatLabelScore(const LabelScore& s) {
  std::string out = fmt::format(
      "ID matching: {} detections of drones labelled, {} wrong ({:.2f}%); refused: {} of "
      "drones, {} of no drone; {} of no drone labelled\n",
      s.labelled, s.wrong, 100.0 * s.wrong_rate(), s.refused_drone, s.refused_clutter,
      s.clutter_labelled);
  out +=
      fmt::format("wrong-label episodes: {}, corrected {}", s.wrong_episodes, s.corrected_episodes);
  if (!s.correction_s.empty()) {
    out += fmt::format(" (median {:.2f} s, max {:.2f} s)", Median(s.correction_s),
                       *std::max_element(s.correction_s.begin(), s.correction_s.end()));
  }
  return out + "\n";
}

nlohmann::json ToJson(const LabelScore& s) {
  nlohmann::json j;
  j["labelled"] = s.labelled;
  j["wrong"] = s.wrong;
  j["wrong_rate"] = s.wrong_rate();
  j["refused_drone"] = s.refused_drone;
  j["refused_clutter"] = s.refused_clutter;
  j["clutter_labelled"] = s.clutter_labelled;
  j["wrong_episodes"] = s.wrong_episodes;
  j["corrected_episodes"] = s.corrected_episodes;
  j["correction_median_s"] =
      s.correction_s.empty() ? nlohmann::json(nullptr) : nlohmann::json(Median(s.correction_s));
  return j;
}

}  // namespace swarmfuse::eval
