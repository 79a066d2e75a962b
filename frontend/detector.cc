#include "frontend/detector.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <string>

namespace swarmfuse::frontend {
namespace {

constexpr int kStride = 16;
constexpr int kChannels = 5;  // objectness, dx, dy, log w, log h

double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

}  // namespace

double Iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

double ContainedShare(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double smaller = std::min(a.area(), b.area());
  return smaller > 0.0 ? (a & b).area() / smaller : 0.0;
}

DroneDetector::DroneDetector(const DetectorOptions& opts) : opts_(opts) {
  const std::string& path = opts.model_path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw ModelError("detector model '" + path + "': file not found");
  }
  try {
    net_ = cv::dnn::readNetFromONNX(path);
  } catch (const cv::Exception& e) {
    throw ModelError("detector model '" + path + "': not a loadable ONNX model (" + e.msg + ")");
  }
  if (net_.empty()) throw ModelError("detector model '" + path + "': the network is empty");
  // A dry run checks the output's shape: 1 x 5 x H/16 x W/16.
  cv::Mat probe(in_h_, in_w_, CV_8UC3, cv::Scalar::all(0));
  cv::Mat out;
  try {
    net_.setInput(cv::dnn::blobFromImage(probe));
    out = net_.forward();
  } catch (const cv::Exception& e) {
    throw ModelError("detector model '" + path + "': cannot run on a " + std::to_string(in_w_) +
                     "x" + std::to_string(in_h_) + " image (" + e.msg + ")");
  }
  if (out.dims != 4 || out.size[1] != kChannels || out.size[2] != in_h_ / kStride ||
      out.size[3] != in_w_ / kStride) {
    throw ModelError("detector model '" + path +
                     "': output is not the 1x5x(H/16)x(W/16) grid of the drone detector");
  }
}

std::vector<ScoredBox> DroneDetector::Detect(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw std::invalid_argument("DroneDetector::Detect: expected a CV_8UC3 colour image");
  }
  cv::setNumThreads(opts_.threads);
  cv::dnn::blobFromImage(bgr, blob_, 1.0, cv::Size(in_w_, in_h_));
  net_.setInput(blob_);
  const cv::Mat out = net_.forward();
  const int gh = out.size[2], gw = out.size[3];
  const float* o = out.ptr<float>();
  const size_t plane = static_cast<size_t>(gh) * gw;
  const double sx = static_cast<double>(bgr.cols) / in_w_,
               sy = static_cast<double>(bgr.rows) / in_h_;
  const double logit = std::log(opts_.score_threshold / (1.0 - opts_.score_threshold));
  std::vector<ScoredBox> cand;
  for (int r = 0; r < gh; ++r) {
    for (int c = 0; c < gw; ++c) {
      const size_t i = static_cast<size_t>(r) * gw + c;
      if (o[i] < logit) continue;
      const double cx = (c + Sigmoid(o[plane + i])) * kStride;
      const double cy = (r + Sigmoid(o[2 * plane + i])) * kStride;
      const double w = kStride * std::exp(std::min(8.0, double(o[3 * plane + i])));
      const double h = kStride * std::exp(std::min(8.0, double(o[4 * plane + i])));
      cand.push_back(
          {cv::Rect2d((cx - 0.5 * w) * sx, (cy - 0.5 * h) * sy, w * sx, h * sy), Sigmoid(o[i])});
    }
  }
  std::sort(cand.begin(), cand.end(),
            [](const ScoredBox& a, const ScoredBox& b) { return a.score > b.score; });
  std::vector<ScoredBox> kept;
  for (const ScoredBox& b : cand) {
    bool dup = false;
    for (const ScoredBox& k : kept) {
      dup = dup || Iou(b.rect, k.rect) > opts_.nms_iou ||
            ContainedShare(b.rect, k.rect) >= opts_.nms_contained;
    }
    if (!dup) kept.push_back(b);
  }
  return kept;
}

}  // namespace swarmfuse::frontend
