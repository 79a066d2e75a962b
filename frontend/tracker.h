// Tracks: one MOSSE tracker (cv::legacy::TrackerMOSSE) per drone box, run on
// every image; the detector's boxes, every N-th image, re-seed the tracks
// they overlap (IoU fusion, as in the paper) and start new ones; a track
// that has had no detector box for too long ends.
#ifndef SWARMFUSE_FRONTEND_TRACKER_H_
#define SWARMFUSE_FRONTEND_TRACKER_H_

#include <opencv2/core.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/tracking/tracking_legacy.hpp>
#include <vector>

#include "frontend/detector.h"
#include "frontend/options.h"

namespace swarmfuse::frontend {

enum class BoxSource { kDetector, kTracker };

struct TrackedBox {
  int track_id = 0;
  cv::Rect2d box;
  BoxSource source = BoxSource::kTracker;
};

struct TrackCounters {
  size_t started = 0, ended = 0, reseeded = 0, duplicates = 0;
  size_t kept_alive = 0;  // tracks a weak detector box kept without re-seeding
  size_t confirmed = 0;   // of the started, by confirm_runs weak boxes in a row
  size_t updates = 0;     // MOSSE updates
  size_t lost = 0;        // of which found no clear peak (the box took its prediction)
};

class TrackSet {
 public:
  explicit TrackSet(const TrackerOptions& opts) : opts_(opts) {}

  // Moves every track onto `gray` (CV_8UC1) with its MOSSE tracker. Each
  // box is first predicted: `ego` (the pixel motion of a distant point from
  // the previous image to this one: K·R·K⁻¹ of the camera's rotation) moves
  // its centre, then the track's velocity; MOSSE searches around the
  // prediction, and a track whose tracker finds no clear peak takes it.
  void Update(const cv::Mat& gray, const cv::Matx33d& ego = cv::Matx33d::eye());
  // Fuses the detector's boxes of this image: re-seeds the best-overlapping
  // track of each box (IoU >= fuse_iou), starts a track for every other box
  // scoring at least start_score,
  // and ends tracks without a detector box for too long.
  void Fuse(const cv::Mat& gray, const std::vector<ScoredBox>& boxes);
  // The live tracks' boxes of this image, cut to the image.
  std::vector<TrackedBox> Boxes() const;
  const TrackCounters& counters() const { return counters_; }
  size_t size() const { return tracks_.size(); }
  // Tracks whose MOSSE update of the last image found no clear peak.
  size_t lost_in_last_update() const { return lost_now_; }

 private:
  struct Track {
    int id = 0;
    cv::Ptr<cv::legacy::TrackerMOSSE> mosse;
    cv::Rect2d box;
    int images_without_detection = 0;
    bool detected_now = false;
    // The box's own motion per image between its last two detector boxes,
    // the ego-rotation's part removed: the prediction adds it.
    cv::Point2d velocity{0.0, 0.0};
    // The last detector box's centre, moved by the ego-rotation since.
    cv::Point2d seed_centre{0.0, 0.0};
    int images_since_seed = -1;  // -1: never seeded
    // MOSSE sees the image shifted by this many pixels (its coordinates
    // plus offset = the image's), so that its search, around its last
    // peak, is centred on the prediction.
    cv::Point offset{0, 0};
    cv::Point2d mosse_centre{0.0, 0.0};  // MOSSE's last peak, its coordinates
    // The box's centre minus MOSSE's window's (nonzero where the window was
    // cut by the image border).
    cv::Point2d box_from_window{0.0, 0.0};
  };
  // A weak box not on a track, and in how many detector runs in a row one
  // was at its place.
  struct Candidate {
    cv::Rect2d box;
    int runs = 0;
  };
  void Seed(const cv::Mat& gray, const cv::Rect2d& box, Track* t);
  // Whether the weak, unused box `b` has now been seen confirm_runs times
  // in a row (updates next_candidates_).
  bool Confirmed(const cv::Rect2d& b);
  // One track's MOSSE update around the predicted centre; false: no peak.
  bool UpdateOne(const cv::Point2d& predicted, Track* t);

  TrackerOptions opts_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
  TrackCounters counters_;
  size_t lost_now_ = 0;
  std::vector<Candidate> candidates_, next_candidates_;
  cv::Rect2d image_;  // the last image's extent
  cv::Mat padded_;    // the image with a replicated border of kPad px
};

}  // namespace swarmfuse::frontend

#endif  // SWARMFUSE_FRONTEND_TRACKER_H_
