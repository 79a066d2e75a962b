// swarmfuse detect --images DIR --camera camera.yaml --out detections.csv:
// runs the visual frontend on a folder of colour and depth images (one
// camera's sequence, listed in DIR/images.csv; docs/frontend.md).
#include <fmt/core.h>
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/frontend_files.h"
#include "apps/progress_bar.h"
#include "frontend/frontend.h"
#include "io/atomic_file.h"

namespace swarmfuse::apps {
namespace {

struct DetectArgs {
  std::string images, camera, out, model = SWARMFUSE_DEFAULT_DETECTOR_MODEL;
  int observer = 0;
  int detect_every = 0;
  bool quiet = false;
};

std::string Row(double t, int observer, const frontend::FrontendDetection& d) {
  const Eigen::Matrix3d& c = d.cov;
  return fmt::format("{},{},-1,{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", t, observer,
                     d.p.x(), d.p.y(), d.p.z(), c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2),
                     c(2, 2), d.box.x, d.box.y, d.box.width, d.box.height, d.track_id,
                     d.source == frontend::BoxSource::kDetector ? "detector" : "tracker",
                     d.depth_m);
}

int RunDetect(const DetectArgs& a) {
  const std::filesystem::path dir(a.images);
  const FrontendCameraFile cam = ReadCameraYaml(a.camera);
  const std::vector<ImageRow> rows = ReadImagesCsv(dir / "images.csv");
  frontend::FrontendOptions opts;
  opts.detector.model_path = a.model;
  if (a.detect_every > 0) opts.tracker.detect_every_n = a.detect_every;
  frontend::Frontend fe(opts, cam);
  std::string csv =
      "t,observer,target,x,y,z,c_xx,c_xy,c_xz,c_yy,c_yz,c_zz,u,v,w,h,track,source,depth_m\n";
  ProgressBar bar("detect", !a.quiet);
  cv::Mat color, depth;
  for (size_t i = 0; i < rows.size(); ++i) {
    LoadImagePair(dir, rows[i], cam.camera, &color, &depth);
    for (const auto& d : fe.Process(color, depth, rows[i].q)) csv += Row(rows[i].t, a.observer, d);
    bar.Update(static_cast<double>(i + 1) / rows.size());
  }
  bar.Finish();
  io::WriteFileAtomic(a.out, csv);
  if (!a.quiet) {
    const frontend::FrontendCounters& c = fe.counters();
    fmt::print(
        "{} images, {} detector runs, {} detections, {} outliers rejected, {} without "
        "depth; wrote {}\n",
        c.images, c.detector_runs, c.detections, c.outliers_rejected, c.no_depth, a.out);
  }
  return 0;
}

}  // namespace

void AddDetectCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<DetectArgs>();
  auto* cmd = app.add_subcommand("detect", "Run the visual frontend on a folder of images");
  cmd->add_option("--images", args->images, "Folder with images.csv, colour and depth images")
      ->required();
  cmd->add_option("--camera", args->camera, "camera.yaml (docs/frontend.md)")->required();
  cmd->add_option("--out", args->out, "detections.csv to write")->required();
  cmd->add_option("--model", args->model, "Detector ONNX model (default: the shipped one)");
  cmd->add_option("--observer", args->observer, "Drone id written in the observer column");
  cmd->add_option("--detect-every", args->detect_every, "Run the detector on every N-th image");
  cmd->add_flag("--quiet", args->quiet, "No progress bar and no summary");
  // An exception reaches main(), which prints it and exits 1.
  cmd->callback([args, &exit_code]() { exit_code = RunDetect(*args); });
}

}  // namespace swarmfuse::apps
