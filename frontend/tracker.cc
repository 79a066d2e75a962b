#include "frontend/tracker.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <tuple>

namespace swarmfuse::frontend {
namespace {

// MOSSE needs a window of about 32 px to find a clear correlation peak in
// noisy images (measured: 27x10 px windows lose every track, 32x32 keep
// them); smaller boxes are grown around
// their centre for the tracker only.
cv::Rect2d TrackableBox(const cv::Rect2d& b, const cv::Size& image) {
  constexpr double kMin = 32.0;
  cv::Rect2d r = b;
  if (r.width < kMin) r.x -= 0.5 * (kMin - r.width), r.width = kMin;
  if (r.height < kMin) r.y -= 0.5 * (kMin - r.height), r.height = kMin;
  return r & cv::Rect2d(0, 0, image.width, image.height);
}

cv::Point2d Centre(const cv::Rect2d& b) { return {b.x + 0.5 * b.width, b.y + 0.5 * b.height}; }

cv::Point2d Apply(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

// MOSSE's search may be shifted this far from its last peak (the padding of
// the image; more than 8 images of the fastest measured rotation).
constexpr int kPad = 64;

}  // namespace

void TrackSet::Seed(const cv::Mat& gray, const cv::Rect2d& box, Track* t) {
  const cv::Rect2d window = TrackableBox(box, gray.size());
  t->mosse = cv::legacy::TrackerMOSSE::create();
  t->mosse->init(gray, window);
  t->offset = {0, 0};
  t->mosse_centre = Centre(window);
  t->box_from_window = Centre(box) - Centre(window);
  const cv::Point2d centre = Centre(box);
  if (t->images_since_seed > 0) t->velocity = (centre - t->seed_centre) / t->images_since_seed;
  t->seed_centre = centre;
  t->images_since_seed = 0;
  t->box = box;
  t->images_without_detection = 0;
  t->detected_now = true;
}

bool TrackSet::UpdateOne(const cv::Point2d& predicted, Track* t) {
  // Shift the image MOSSE sees so that its last peak falls on the
  // predicted window centre: MOSSE pixel (x, y) = image pixel (x, y) + offset.
  const cv::Point2d want = predicted - t->box_from_window - t->mosse_centre;
  t->offset = {std::clamp(static_cast<int>(std::lround(want.x)), -kPad, kPad),
               std::clamp(static_cast<int>(std::lround(want.y)), -kPad, kPad)};
  const cv::Mat view = padded_(cv::Rect(kPad + t->offset.x, kPad + t->offset.y,
                                        padded_.cols - 2 * kPad, padded_.rows - 2 * kPad));
  cv::Rect2d found;
  if (!t->mosse->update(view, found)) return false;
  t->mosse_centre = Centre(found);
  const cv::Point2d c = t->mosse_centre + cv::Point2d(t->offset) + t->box_from_window;
  t->box.x = c.x - 0.5 * t->box.width;
  t->box.y = c.y - 0.5 * t->box.height;
  return true;
}

void TrackSet::Update(const cv::Mat& gray, const cv::Matx33d& ego) {
  image_ = cv::Rect2d(0, 0, gray.cols, gray.rows);
  cv::copyMakeBorder(gray, padded_, kPad, kPad, kPad, kPad, cv::BORDER_REPLICATE);
  const cv::Rect2d image(0, 0, gray.cols, gray.rows);
  std::vector<Track> kept;
  kept.reserve(tracks_.size());
  lost_now_ = 0;
  for (Track& t : tracks_) {
    t.detected_now = false;
    ++t.images_without_detection;
    // The prediction: the ego-rotation's pixel motion, then the track's own.
    t.seed_centre = Apply(ego, t.seed_centre);
    const cv::Point2d predicted = Apply(ego, Centre(t.box)) + t.velocity;
    ++counters_.updates;
    if (!UpdateOne(predicted, &t)) {
      // No clear correlation peak (small, noisy windows): the box takes its
      // prediction until the next detector box, or the track ends.
      t.box.x = predicted.x - 0.5 * t.box.width;
      t.box.y = predicted.y - 0.5 * t.box.height;
      ++counters_.lost;
      ++lost_now_;
    }
    // A drone leaving the image: once most of its box is outside, the
    // track ends (the detector sees only the part inside).
    if ((t.box & image).area() < opts_.min_inside_share * t.box.area()) {
      ++counters_.ended;
      continue;
    }
    ++t.images_since_seed;
    kept.push_back(std::move(t));
  }
  tracks_ = std::move(kept);
}

void TrackSet::Fuse(const cv::Mat& gray, const std::vector<ScoredBox>& boxes) {
  image_ = cv::Rect2d(0, 0, gray.cols, gray.rows);
  // Greedy matching by IoU, best pairs first.
  std::vector<std::tuple<double, size_t, size_t>> pairs;
  for (size_t b = 0; b < boxes.size(); ++b) {
    for (size_t t = 0; t < tracks_.size(); ++t) {
      const double iou = Iou(boxes[b].rect, tracks_[t].box);
      if (iou >= opts_.fuse_iou) pairs.emplace_back(iou, b, t);
    }
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const auto& x, const auto& y) { return std::get<0>(x) > std::get<0>(y); });
  std::vector<bool> box_used(boxes.size(), false), track_used(tracks_.size(), false);
  for (const auto& [iou, b, t] : pairs) {
    if (box_used[b] || track_used[t]) continue;
    box_used[b] = track_used[t] = true;
    if (boxes[b].score < opts_.reseed_score) {
      tracks_[t].images_without_detection = 0;  // weak evidence: kept, not moved
      ++counters_.kept_alive;
      continue;
    }
    Seed(gray, boxes[b].rect, &tracks_[t]);
    ++counters_.reseeded;
  }
  next_candidates_.clear();
  for (size_t b = 0; b < boxes.size(); ++b) {
    if (box_used[b]) continue;
    if (boxes[b].score < opts_.start_score) {
      // Keep-alive boxes (below reseed_score) never count towards a start.
      if (boxes[b].score < opts_.reseed_score || !Confirmed(boxes[b].rect)) continue;
      ++counters_.confirmed;
    }
    Track t;
    t.id = next_id_++;
    Seed(gray, boxes[b].rect, &t);
    tracks_.push_back(std::move(t));
    ++counters_.started;
  }
  candidates_.swap(next_candidates_);
  // Tracks without detections for too long end; of two tracks on the same
  // drone, the younger (higher id) ends.
  std::vector<Track> kept;
  for (Track& t : tracks_) {
    if (t.images_without_detection > opts_.max_images_without_detection) {
      ++counters_.ended;
      continue;
    }
    bool dup = false;
    for (const Track& k : kept) {
      dup = dup || Iou(k.box, t.box) > opts_.duplicate_iou ||
            ContainedShare(k.box, t.box) >= opts_.duplicate_contained;
    }
    if (dup) {
      ++counters_.duplicates;
      ++counters_.ended;
      continue;
    }
    kept.push_back(std::move(t));
  }
  tracks_ = std::move(kept);
}

bool TrackSet::Confirmed(const cv::Rect2d& b) {
  if (opts_.confirm_runs <= 0) return false;
  Candidate c{b, 1};
  for (const Candidate& k : candidates_) {
    if (Iou(k.box, b) >= opts_.confirm_iou) c.runs = std::max(c.runs, k.runs + 1);
  }
  if (c.runs >= opts_.confirm_runs) return true;
  next_candidates_.push_back(c);
  return false;
}

std::vector<TrackedBox> TrackSet::Boxes() const {
  std::vector<TrackedBox> out;
  out.reserve(tracks_.size());
  for (const Track& t : tracks_) {
    // The part inside the image (a predicted box may reach beyond it).
    const cv::Rect2d inside = image_.area() > 0.0 ? t.box & image_ : t.box;
    out.push_back({t.id, inside, t.detected_now ? BoxSource::kDetector : BoxSource::kTracker});
  }
  return out;
}

}  // namespace swarmfuse::frontend
