// DroneDetector: the single-stage CNN (frontend/training) through cv::dnn.
// Its output is a grid (stride 16) of objectness, centre offset and log size.
#ifndef SWARMFUSE_FRONTEND_DETECTOR_H_
#define SWARMFUSE_FRONTEND_DETECTOR_H_

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <stdexcept>
#include <vector>

#include "frontend/options.h"

namespace swarmfuse::frontend {

struct ScoredBox {
  cv::Rect2d rect;
  double score = 0.0;
};

// Intersection over union of two boxes.
double Iou(const cv::Rect2d& a, const cv::Rect2d& b);
// The share of the smaller box's area inside the other.
double ContainedShare(const cv::Rect2d& a, const cv::Rect2d& b);

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class DroneDetector {
 public:
  // Loads the ONNX model; ModelError naming the file when it is missing or
  // not a model of this detector's shape.
  explicit DroneDetector(const DetectorOptions& opts);

  // Boxes in the pixels of `bgr` (CV_8UC3, any size: resized to the
  // network's input), after non-maximum suppression.
  std::vector<ScoredBox> Detect(const cv::Mat& bgr);

  int input_width() const { return in_w_; }
  int input_height() const { return in_h_; }

 private:
  DetectorOptions opts_;
  cv::dnn::Net net_;
  int in_w_ = 320, in_h_ = 192;
  cv::Mat blob_;
};

}  // namespace swarmfuse::frontend

#endif  // SWARMFUSE_FRONTEND_DETECTOR_H_
