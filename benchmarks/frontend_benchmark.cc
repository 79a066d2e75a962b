// The visual frontend's costs on 2 cores (docs/frontend.md, timing table):
// the renderer per image, the detector per image, one MOSSE tracker update
// per box, and the whole frontend per image along a flight (detector every
// N-th image, amortized). Images are rendered from five_drone_formation with
// seed 900 (never used for training).
#include <benchmark/benchmark.h>

#include <memory>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "frontend/frontend.h"
#include "render/flight_camera.h"
#include "sim/detection_model.h"
#include "sim/scenario.h"

namespace swarmfuse {
namespace {

constexpr uint64_t kSeed = 900;

render::FlightCamera& Camera() {
  static render::FlightCamera cam(sim::BuiltinScenario("five_drone_formation"), kSeed, {});
  return cam;
}

frontend::StereoCamera Stereo() {
  frontend::StereoCamera s;
  s.camera = Camera().camera();
  return s;
}

frontend::FrontendOptions Options() {
  frontend::FrontendOptions o;
  o.detector.model_path = SWARMFUSE_DEFAULT_DETECTOR_MODEL;
  return o;
}

// A flight's images of drone 0, rendered once: 20 s at 20 Hz from t = 20 s.
const std::vector<render::RenderedImage>& Flight() {
  static const std::vector<render::RenderedImage> images = [] {
    std::vector<render::RenderedImage> v(400);
    for (size_t k = 0; k < v.size(); ++k) {
      Camera().Render(400 + k, 0, Camera().Poses(400 + k), &v[k]);
      v[k].color = v[k].color.clone();
      v[k].depth = v[k].depth.clone();
    }
    return v;
  }();
  return images;
}

void BM_RenderImage(benchmark::State& state) {
  render::RenderedImage img;
  Camera().Render(399, 0, Camera().Poses(399), &img);  // the context, before timing
  size_t k = 400;
  for (auto _ : state) {
    Camera().Render(k, k % 5, Camera().Poses(k), &img);
    ++k;
  }
}
BENCHMARK(BM_RenderImage)->Unit(benchmark::kMillisecond);

void BM_DetectorImage(benchmark::State& state) {
  frontend::DroneDetector det(Options().detector);
  const std::vector<render::RenderedImage>& flight = Flight();  // rendered before timing
  size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(det.Detect(flight[k++ % flight.size()].color));
}
BENCHMARK(BM_DetectorImage)->Unit(benchmark::kMillisecond);

// One MOSSE update of a drone-sized box (30 x 12 px, grown to the tracker's
// 32 px window) on consecutive images.
void BM_TrackerPerBox(benchmark::State& state) {
  cv::Mat gray;
  cv::cvtColor(Flight()[0].color, gray, cv::COLOR_BGR2GRAY);
  auto mosse = cv::legacy::TrackerMOSSE::create();
  mosse->init(gray, cv::Rect2d(140, 80, 32, 32));
  std::vector<cv::Mat> grays(16);
  for (size_t k = 0; k < grays.size(); ++k)
    cv::cvtColor(Flight()[k].color, grays[k], cv::COLOR_BGR2GRAY);
  size_t k = 0;
  for (auto _ : state) {
    cv::Rect2d box(140, 80, 32, 32);
    benchmark::DoNotOptimize(mosse->update(grays[k++ % grays.size()], box));
  }
}
BENCHMARK(BM_TrackerPerBox)->Unit(benchmark::kMicrosecond);

// The observer's attitudes along the flight (for the frontend's roll, pitch
// and, when predicted, ego-rotation).
const std::vector<Eigen::Quaterniond>& Attitudes() {
  static const std::vector<Eigen::Quaterniond> q = [] {
    std::vector<Eigen::Quaterniond> v(Flight().size());
    for (size_t k = 0; k < v.size(); ++k) v[k] = Camera().Poses(400 + k)[0].q;
    return v;
  }();
  return q;
}

// The frontend per image over the flight, detector at its default rate
// (the mean over the 400 images: the detector amortized).
void BM_FrontendPerImage(benchmark::State& state) {
  Attitudes();
  std::unique_ptr<frontend::Frontend> fe;
  size_t k = 0;
  for (auto _ : state) {
    if (k % Flight().size() == 0) {
      state.PauseTiming();
      fe = std::make_unique<frontend::Frontend>(Options(), Stereo());
      state.ResumeTiming();
    }
    const size_t i = k++ % Flight().size();
    const render::RenderedImage& img = Flight()[i];
    benchmark::DoNotOptimize(fe->Process(img.color, img.depth, Attitudes()[i]));
  }
}
BENCHMARK(BM_FrontendPerImage)->Unit(benchmark::kMillisecond)->Iterations(400);

}  // namespace
}  // namespace swarmfuse

BENCHMARK_MAIN();
