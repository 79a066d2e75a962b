// The wrong-label rate of the estimators' ID matching (estimator/
// association.h), scored against the renderer's truth of each frontend
// detection (SwarmLog::detection_truth).
#ifndef SWARMFUSE_EVAL_LABELS_H_
#define SWARMFUSE_EVAL_LABELS_H_

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "core/measurements.h"
#include "core/relative_estimator.h"

namespace swarmfuse::eval {

// SwarmLog::detection_truth by detection: (t, observer, track) → the drone
// drawn (kAnonymousDrone: none). One detection per track and image, so the
// key is unique; t is matched to the microsecond.
class DetectionTruthIndex {
 public:
  explicit DetectionTruthIndex(const std::vector<DetectionTruth>& truth);
  // nullopt: the detection has no truth row.
  std::optional<DroneId> Drawn(Time t, DroneId observer, int track_id) const;

 private:
  using Key = std::tuple<int64_t, DroneId, int>;  // µs, observer, track
  static Key KeyOf(Time t, DroneId observer, int track_id);
  std::map<Key, DroneId> drawn_;
};

struct LabelScore {
  size_t labelled = 0;          // detections of a drone given a label
  size_t wrong = 0;             // ... given another drone's
  size_t clutter_labelled = 0;  // boxes of no drone given a label
  size_t refused_drone = 0;     // boxes of a drone refused (no drone within the gate)
  size_t refused_clutter = 0;   // boxes of no drone refused
  size_t without_truth = 0;     // labels whose detection has no truth row
  // Wrong-label episodes of one track in one estimator: how many, how many
  // were corrected (the track later labelled right), and how long that took.
  size_t wrong_episodes = 0, corrected_episodes = 0;
  std::vector<double> correction_s;
  double wrong_rate() const { return labelled ? double(wrong) / labelled : 0.0; }
};

// Labels after `from_t` only (0: all).
LabelScore ScoreLabels(const std::vector<DetectionLabel>& labels,
                       const std::vector<DetectionTruth>& truth, double from_t = 0.0);

// A few lines for `swarmfuse eval`, and the same figures as JSON.
std::string FormatLabelScore(const LabelScore& s);
nlohmann::json ToJson(const LabelScore& s);

}  // namespace swarmfuse::eval

#endif  // SWARMFUSE_EVAL_LABELS_H_
