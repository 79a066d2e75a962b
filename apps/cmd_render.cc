// swarmfuse render --scenario S --seed N --out DIR: renders every drone's
// camera along a simulated flight and writes image folders (docs/frontend.md):
//   DIR/camera.yaml
//   DIR/drone_<id>/images.csv, boxes.csv, color/NNNNNN.png, depth/NNNNNN.png
// The folders are what `swarmfuse detect` reads and what the detector's
// training script (frontend/training) learns from.
#include <fmt/core.h>
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/frontend_detections.h"
#include "apps/frontend_files.h"
#include "apps/progress_bar.h"
#include "apps/provenance.h"
#include "io/atomic_file.h"
#include "render/flight_camera.h"
#include "sim/detection_model.h"
#include "sim/scenario.h"

namespace swarmfuse::apps {
namespace {

struct RenderArgs {
  std::string scenario;
  std::optional<uint64_t> seed;
  std::string out;
  int every = 1;
  double max_duration_s = 0.0;
  bool random_poses = false;
  bool force = false;
  bool quiet = false;
};

void WritePng(const std::filesystem::path& path, const cv::Mat& img) {
  if (!cv::imwrite(path.string(), img)) {
    throw std::runtime_error(path.string() + ": cannot write the image");
  }
}

int RunRender(const RenderArgs& a) {
  const std::filesystem::path out(a.out);
  if (!OutputDirUsable(out, a.force)) return 1;
  if (a.every < 1) {
    fmt::print(stderr, "render: --every must be >= 1\n");
    return 1;
  }
  const sim::Scenario scenario = sim::LoadScenario(a.scenario);
  const uint64_t seed = a.seed.value_or(scenario.seed);
  render::FlightCamera cam(scenario, seed, {});
  std::filesystem::create_directories(out);
  io::WriteFileAtomic(out / "camera.yaml",
                      CameraYamlText(FrontendCamera(scenario.sensors.detection, cam.camera())));
  const std::vector<DroneId>& ids = cam.ids();
  std::vector<std::string> images(ids.size()), boxes(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    const std::filesystem::path d = out / fmt::format("drone_{}", ids[i]);
    std::filesystem::create_directories(d / "color");
    std::filesystem::create_directories(d / "depth");
    images[i] = "t,observer,color,depth,qx,qy,qz,qw\n";
    boxes[i] = "color,drone,x,y,w,h,distance_m,visible_fraction,unclipped_area_px,px,py,pz\n";
  }
  const size_t frames = cam.Frames(a.max_duration_s);
  ProgressBar bar("render", !a.quiet);
  render::RenderedImage img;
  for (size_t k = 0; k < frames; k += a.every) {
    const std::vector<render::DronePose> flown = cam.Poses(k);
    for (size_t i = 0; i < ids.size(); ++i) {
      const std::vector<render::DronePose> poses = a.random_poses ? cam.RandomPoses(k, i) : flown;
      cam.Render(k, i, poses, &img);
      const std::string name = fmt::format("{:06d}.png", k);
      const std::filesystem::path d = out / fmt::format("drone_{}", ids[i]);
      WritePng(d / "color" / name, img.color);
      WritePng(d / "depth" / name, img.depth);
      const Eigen::Quaterniond& q = poses[i].q;
      images[i] += fmt::format("{},{},color/{},depth/{},{},{},{},{}\n", cam.Time(k), ids[i], name,
                               name, q.x(), q.y(), q.z(), q.w());
      for (const render::TrueBox& b : img.boxes) {
        boxes[i] +=
            fmt::format("color/{},{},{},{},{},{},{},{},{},{},{},{}\n", name, ids[b.drone], b.box.x,
                        b.box.y, b.box.width, b.box.height, b.distance_m, b.visible_fraction,
                        b.unclipped_area_px, b.p_camera.x(), b.p_camera.y(), b.p_camera.z());
      }
    }
    bar.Update(static_cast<double>(k + 1) / frames);
  }
  bar.Finish();
  for (size_t i = 0; i < ids.size(); ++i) {
    const std::filesystem::path d = out / fmt::format("drone_{}", ids[i]);
    io::WriteFileAtomic(d / "images.csv", images[i]);
    io::WriteFileAtomic(d / "boxes.csv", boxes[i]);
  }
  if (!a.quiet) {
    fmt::print("rendered {} images of {} drones ({}x{}) into {}\n",
               (frames + a.every - 1) / a.every, ids.size(), cam.camera().width,
               cam.camera().height, a.out);
  }
  return 0;
}

}  // namespace

void AddRenderCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand("render", "Render every drone's camera images along a flight");
  cmd->add_option("--scenario", args->scenario, "Built-in scenario or a scenario YAML file")
      ->required();
  cmd->add_option("--seed", args->seed, "Random seed (default: the scenario's own seed)");
  cmd->add_option("--out", args->out, "Directory to create")->required();
  cmd->add_option("--every", args->every, "Render every K-th image of the 20 Hz stream");
  cmd->add_option("--max-duration", args->max_duration_s, "Stop after this many seconds");
  cmd->add_flag("--random-poses", args->random_poses,
                "Random drone poses in the flight volume instead of the flight (training views)");
  cmd->add_flag("--force", args->force, "Write into --out even if it is not empty");
  cmd->add_flag("--quiet", args->quiet, "No progress bar and no summary");
  cmd->callback([args, &exit_code]() { exit_code = RunRender(*args); });
}

}  // namespace swarmfuse::apps
