#include "frontend/tracker.h"

#include <algorithm>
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

}  // namespace

void TrackSet::Seed(const cv::Mat& gray, const cv::Rect2d& box, Track* t) {
  t->mosse = cv::legacy::TrackerMOSSE::create();
  t->mosse->init(gray, TrackableBox(box, gray.size()));
  const cv::Point2d centre(box.x + 0.5 * box.width, box.y + 0.5 * box.height);
  if (t->images_since_seed > 0) t->velocity = (centre - t->seed_centre) / t->images_since_seed;
  t->seed_centre = centre;
  t->images_since_seed = 0;
  t->box = box;
  t->images_without_detection = 0;
  t->detected_now = true;
}

void TrackSet::Update(const cv::Mat& gray) {
  std::vector<Track> kept;
  kept.reserve(tracks_.size());
  for (Track& t : tracks_) {
    t.detected_now = false;
    ++t.images_without_detection;
    cv::Rect2d moved = TrackableBox(t.box, gray.size());
    const cv::Rect2d before = moved;
    if (moved.area() <= 0.0) {
      ++counters_.ended;
      continue;
    }
    ++counters_.updates;
    if (t.mosse->update(gray, moved)) {
      // The tracker keeps its own (possibly grown) size: move the box only.
      t.box.x += moved.x - before.x;
      t.box.y += moved.y - before.y;
    } else {
      // No clear correlation peak (small, noisy windows): the box moves on
      // at its velocity until the next detector box, or the track ends.
      t.box.x += t.velocity.x;
      t.box.y += t.velocity.y;
      ++counters_.lost;
    }
    ++t.images_since_seed;
    kept.push_back(std::move(t));
  }
  tracks_ = std::move(kept);
}

void TrackSet::Fuse(const cv::Mat& gray, const std::vector<ScoredBox>& boxes) {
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
    Seed(gray, boxes[b].rect, &tracks_[t]);
    ++counters_.reseeded;
  }
  for (size_t b = 0; b < boxes.size(); ++b) {
    if (box_used[b]) continue;
    Track t;
    t.id = next_id_++;
    Seed(gray, boxes[b].rect, &t);
    tracks_.push_back(std::move(t));
    ++counters_.started;
  }
  // Tracks without detections for too long end; of two tracks on the same
  // drone, the younger (higher id) ends.
  std::vector<Track> kept;
  for (Track& t : tracks_) {
    if (t.images_without_detection > opts_.max_images_without_detection) {
      ++counters_.ended;
      continue;
    }
    bool dup = false;
    for (const Track& k : kept) dup = dup || Iou(k.box, t.box) > opts_.duplicate_iou;
    if (dup) {
      ++counters_.duplicates;
      ++counters_.ended;
      continue;
    }
    kept.push_back(std::move(t));
  }
  tracks_ = std::move(kept);
}

std::vector<TrackedBox> TrackSet::Boxes() const {
  std::vector<TrackedBox> out;
  out.reserve(tracks_.size());
  for (const Track& t : tracks_) {
    out.push_back({t.id, t.box, t.detected_now ? BoxSource::kDetector : BoxSource::kTracker});
  }
  return out;
}

}  // namespace swarmfuse::frontend
