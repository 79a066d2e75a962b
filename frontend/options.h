// The frontend's options and camera, declared once (docs/frontend.md).
#ifndef SWARMFUSE_FRONTEND_OPTIONS_H_
#define SWARMFUSE_FRONTEND_OPTIONS_H_

#include <string>

#include "core/swarm_log.h"

namespace swarmfuse::frontend {

// The camera: pinhole model and extrinsics (body ← camera), and the stereo
// depth noise σ_z = z²·disparity_std_px / (depth_focal_px·baseline_m).
struct StereoCamera {
  CameraModel camera;
  double baseline_m = 0.05;
  double disparity_std_px = 0.08;
  double depth_focal_px = 430.0;  // of the stereo pair, which may differ from the colour image's
};

struct DetectorOptions {
  std::string model_path;  // ONNX file (frontend/model/drone_detector.onnx)
  // Objectness (after the sigmoid) of the boxes returned: they may keep a
  // track alive (below TrackerOptions::reseed_score) or re-seed it; only
  // boxes of at least TrackerOptions::start_score start one (or weaker ones
  // seen TrackerOptions::confirm_runs times in a row).
  double score_threshold = 0.15;
  double nms_iou = 0.4;  // boxes overlapping more are one drone
  // A box lying this much (intersection over its own area) inside a
  // higher-scoring box is a part of the same drone (near drones get a box
  // of the whole and one of a part). 1: off.
  double nms_contained = 0.7;
  int threads = 2;  // cv::setNumThreads for the DNN
};

struct TrackerOptions {
  // The detector runs on every N-th image, MOSSE trackers on every image.
  // Default from the measured costs (docs/frontend.md, timing table).
  int detect_every_n = 3;
  double fuse_iou = 0.3;  // a detector box re-seeds the track it overlaps this much
  // A track without a detector box for more images than this ends.
  int max_images_without_detection = 8;
  double duplicate_iou = 0.6;  // two tracks overlapping this much: the younger ends
  // ... or one lying this much (intersection over its own area) inside the other.
  double duplicate_contained = 0.7;
  // A track whose (predicted) box has less than this share of its area
  // inside the image ends: the drone left the image.
  double min_inside_share = 0.5;
  // A detector box must score this much to start a track (the detector's
  // score_threshold, lower, is enough to re-seed one).
  double start_score = 0.5;
  // A detector box scoring below this (but at least the detector's
  // score_threshold) that overlaps a track keeps the track alive without
  // re-seeding it: the tracker's box stays (weak boxes of small drones are
  // poorly placed). 0: every box re-seeds.
  double reseed_score = 0.3;
  // A weaker box (below start_score, at least reseed_score) also starts a
  // track once such boxes at the same place (IoU >= confirm_iou) have come
  // from this many detector runs in a row: small, far drones often score
  // 0.3-0.5 for seconds. 0: off.
  int confirm_runs = 4;
  double confirm_iou = 0.5;
  // Predict each box's motion from the observer's rotation between images
  // (pixel motion of a distant point, K·R·K⁻¹) plus the track's own
  // velocity, and centre MOSSE's search there.
  bool predict_ego_rotation = false;
  // Besides every N-th image, run the detector on an image where some
  // track's MOSSE update found no clear peak, at least this many images
  // after the last detector run (0: never).
  int redetect_on_lost_after = 0;
};

struct DepthOptions {
  // The central window: this fraction of the box's width and height, at
  // least min_window_px on a side.
  double window_fraction = 0.5;
  int min_window_px = 3;
  // Valid depths are split into clusters where sorted neighbours differ by
  // more than max(cluster_gap_m, cluster_gap_sigmas·σ_z); the nearest
  // cluster with at least min_cluster_share of the valid pixels (and
  // min_cluster_px) is the drone: its median is the depth.
  double cluster_gap_m = 0.08;
  double cluster_gap_sigmas = 4.0;
  double min_cluster_share = 0.15;
  int min_cluster_px = 3;
  // The camera sees the front of the drone's body; its centre is this much
  // farther (half the body's depth).
  double surface_to_centre_m = 0.05;
  // The box's centre is this much below the body's origin (the legs hang
  // below the body, the rotors sit a little above it); added to the
  // back-projected point's height in the yaw-aligned frame.
  double body_above_box_centre_m = 0.03;
};

struct OutlierOptions {
  // The drone's real width; seen from any side the box spans between
  // drone_width_m and drone_width_m·√2 (the rotors' diagonal), so the test
  // compares with their middle.
  double drone_width_m = 0.35;
  // Rejected when the box's width at its depth is off by more than this
  // factor (either way). Boxes cut by the image border are only tested for
  // being too big.
  double max_size_ratio = 1.6;
  // A box narrower at its depth than a drone seen side-on (drone_width_m,
  // the narrowest a whole drone looks), by at most max_size_ratio, is grown
  // about its centre, keeping its aspect, to that width before the test:
  // the detector often boxes only part of a small, far drone. Boxes cut by
  // the image border are not grown.
  bool grow_narrow_boxes = true;
};

struct FrontendOptions {
  DetectorOptions detector;
  TrackerOptions tracker;
  DepthOptions depth;
  OutlierOptions outlier;
  double pixel_std_px = 2.0;  // σ of the box centre, per axis
};

}  // namespace swarmfuse::frontend

#endif  // SWARMFUSE_FRONTEND_OPTIONS_H_
