// The visual frontend of one camera: colour + depth images in, anonymous 3-D
// detections of drones out (docs/frontend.md).
//
//   Frontend fe(options, camera);
//   for each image: auto dets = fe.Process(color, depth, q_world_body);
//
// Per image: MOSSE trackers move every track (searching where the track's
// velocity, and optionally the observer's rotation since the last image,
// puts it); on every N-th image the CNN detector runs and its boxes re-seed
// tracks or (scoring at least start_score) start them; each track's box gets
// the near-mode depth of its central window, is back-projected with the
// pinhole model and rotated into the observer's yaw-aligned body frame
// (roll and pitch of q_world_body); a box whose width at that depth is not
// a drone's is rejected as an outlier (counted).
#ifndef SWARMFUSE_FRONTEND_FRONTEND_H_
#define SWARMFUSE_FRONTEND_FRONTEND_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "frontend/depth.h"
#include "frontend/detector.h"
#include "frontend/options.h"
#include "frontend/tracker.h"

namespace swarmfuse::frontend {

struct FrontendDetection {
  int track_id = 0;
  cv::Rect2d box;  // px
  BoxSource source = BoxSource::kTracker;
  double depth_m = 0.0;  // of the box's depth cluster (the drone's surface)
  // The drone's centre in the observer's yaw-aligned body frame, and its
  // covariance (pixel noise and stereo depth noise), m and m².
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_camera = Eigen::Vector3d::Zero();
};

struct FrontendCounters {
  size_t images = 0;
  size_t detector_runs = 0;
  size_t detector_boxes = 0;
  size_t boxes = 0;              // track boxes considered
  size_t no_depth = 0;           // boxes without a valid depth cluster (dropped)
  size_t outliers_rejected = 0;  // boxes failing the box-size test
  size_t detections = 0;         // returned
};

// Wall times of the last image, ms.
struct FrontendTiming {
  double detector_ms = 0.0;  // 0 on images without a detector run
  double tracker_ms = 0.0;
  double total_ms = 0.0;
};

// Whether the detector runs on image `image_index` (0-based), the last run
// `images_since_detection` images before, when `tracks_lost` tracks found
// no MOSSE peak on it: every N-th image, and with redetect_on_lost_after > 0
// also after a lost peak, at least that many images after the last run.
bool DetectorDue(size_t image_index, int images_since_detection, size_t tracks_lost,
                 const TrackerOptions& o);

// The box-size test: the box's width at depth z against the drone's.
bool BoxSizePlausible(const cv::Rect2d& box, double z_m, const CameraModel& cam,
                      const OutlierOptions& opts);

// The box grown to a side-on drone's width at depth z (centre and aspect
// kept) when OutlierOptions::grow_narrow_boxes says so; else `box`.
cv::Rect2d GrowNarrowBox(const cv::Rect2d& box, double z_m, const CameraModel& cam,
                         const OutlierOptions& opts);

// A box centre (u, v) at depth z to the camera frame, with its covariance.
void BackProject(double u, double v, double z, double pixel_std, double depth_std,
                 const CameraModel& cam, Eigen::Vector3d* p, Eigen::Matrix3d* cov);

class Frontend {
 public:
  // Loads the model (ModelError naming the file); std::invalid_argument on
  // bad options.
  Frontend(const FrontendOptions& opts, const StereoCamera& camera);

  // `color`: CV_8UC3 of the camera's size; `depth_mm`: CV_16UC1 of the same
  // size (std::invalid_argument otherwise, saying which and what).
  std::vector<FrontendDetection> Process(const cv::Mat& color, const cv::Mat& depth_mm,
                                         const Eigen::Quaterniond& q_world_body);

  const FrontendCounters& counters() const { return counters_; }
  const TrackCounters& track_counters() const { return tracks_.counters(); }
  // The tracks' boxes of the last image, before the depth and size tests.
  std::vector<TrackedBox> track_boxes() const { return tracks_.Boxes(); }
  const FrontendTiming& last_timing() const { return timing_; }
  const FrontendOptions& options() const { return opts_; }
  const StereoCamera& camera() const { return cam_; }

 private:
  bool ToDetection(const TrackedBox& t, const cv::Mat& depth_mm, const Eigen::Matrix3d& R_ya_cam,
                   const Eigen::Matrix3d& R_ya_body, FrontendDetection* out);
  // The pixel motion of a distant point from the previous image to this one
  // (K·R·K⁻¹), from the camera's attitude; identity on the first image.
  cv::Matx33d EgoMotion(const Eigen::Matrix3d& R_world_cam) const;

  FrontendOptions opts_;
  StereoCamera cam_;
  DroneDetector detector_;
  TrackSet tracks_;
  FrontendCounters counters_;
  FrontendTiming timing_;
  cv::Mat gray_;
  Eigen::Matrix3d R_world_cam_prev_ = Eigen::Matrix3d::Identity();
  int images_since_detection_ = 0;  // images since the last detector run
  std::vector<float> scratch_;
};

}  // namespace swarmfuse::frontend

#endif  // SWARMFUSE_FRONTEND_FRONTEND_H_
