// swarmfuse simulate --scenario <name|file.yaml> --seed N --out DIR
// [--detections model|frontend] [--save-images DIR]: flies a scenario in the
// simulator and writes the log; with the frontend, the detections come from
// rendered images (apps/frontend_detections.h).
#include <fmt/core.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "apps/commands.h"
#include "apps/frontend_detections.h"
#include "apps/progress_bar.h"
#include "apps/provenance.h"
#include "io/log_writer.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace swarmfuse::apps {
namespace {

std::string BuiltinList() {
  std::string s;
  for (const std::string& n : sim::BuiltinScenarioNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void PrintSummary(const SwarmLog& log, double wall_s, const FrontendSimStats* fe) {
  std::map<DroneId, double> path;
  std::map<DroneId, Eigen::Vector3d> last;
  Time t0 = 0.0, t1 = 0.0;
  for (const GroundTruthSample& g : log.groundtruth) {
    auto it = last.find(g.drone);
    if (it != last.end()) path[g.drone] += (g.p - it->second).norm();
    last[g.drone] = g.p;
    t1 = std::max(t1, g.t);
  }
  if (!log.groundtruth.empty()) t0 = log.groundtruth.front().t;
  size_t anonymous = 0;
  for (const Detection& d : log.detections) anonymous += d.target == kAnonymousDrone;
  fmt::print("scenario   {} (seed {})\n", log.meta.provenance.scenario, log.meta.provenance.seed);
  fmt::print("duration   {:.1f} s, {} drones\n", t1 - t0, log.meta.drones.size());
  for (DroneId id : log.meta.drones) fmt::print("  drone {:<3} path {:6.1f} m\n", id, path[id]);
  fmt::print("groundtruth {:>8}\n", log.groundtruth.size());
  fmt::print("vio         {:>8}\n", log.vio.size());
  fmt::print("uwb         {:>8}\n", log.uwb.size());
  fmt::print("detections  {:>8}{}\n", log.detections.size(),
             anonymous ? fmt::format(" ({} anonymous)", anonymous) : std::string());
  if (fe) {
    fmt::print(
        "  frontend: {} images, {} boxes of no drone, {} rejected by the box-size test; "
        "render {:.1f} s, frontend {:.1f} s\n",
        fe->images, fe->clutter, fe->outliers_rejected, fe->render_s, fe->frontend_s);
  }
  fmt::print("simulated in {:.2f} s\n", wall_s);
}

}  // namespace

void AddSimulateCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scenario;
    std::optional<uint64_t> seed;
    std::string out;
    std::string detections;  // empty: the scenario's own source
    FrontendSimOptions frontend;
    bool force = false;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("simulate", "Simulate a swarm flight and write its log");
  cmd->add_option("--scenario", args->scenario,
                  "Built-in scenario (" + BuiltinList() + ") or a scenario YAML file")
      ->required();
  cmd->add_option("--seed", args->seed, "Random seed (default: the scenario's own seed)");
  cmd->add_option("--out", args->out, "Log directory to create")->required();
  cmd->add_option("--detections", args->detections,
                  "Detection source: 'model' (geometric, fast) or 'frontend' (rendered images, "
                  "detector and trackers); default: the scenario's sensors.detection.source")
      ->check(CLI::IsMember({"model", "frontend"}));
  cmd->add_option("--save-images", args->frontend.save_images_dir,
                  "With the frontend: keep every image, with its boxes drawn, in this directory");
  cmd->add_option("--model", args->frontend.model,
                  "Detector ONNX model (default: the shipped one)");
  cmd->add_flag("--force", args->force, "Write into --out even if it is not empty");
  cmd->add_flag("--quiet", args->quiet, "No progress bar and no summary");
  cmd->callback([args, &exit_code]() {
    const std::filesystem::path out(args->out);
    if (!OutputDirUsable(out, args->force)) {
      exit_code = 1;
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    sim::Scenario scenario = sim::LoadScenario(args->scenario);
    sim::DetectionSource& source = scenario.sensors.detection.source;
    if (!args->detections.empty()) {
      source = args->detections == "frontend" ? sim::DetectionSource::kFrontend
                                              : sim::DetectionSource::kModel;
    }
    if (!args->frontend.save_images_dir.empty() && source != sim::DetectionSource::kFrontend) {
      fmt::print(stderr, "simulate: --save-images needs --detections frontend\n");
      exit_code = 1;
      return;
    }
    const uint64_t seed = args->seed.value_or(scenario.seed);
    SwarmLog log;
    FrontendSimStats fe;
    {
      ProgressBar bar("simulate", !args->quiet);
      log = SimulateScenarioLog(
          scenario, seed, args->frontend, [&bar](double f) { bar.Update(f); }, &fe);
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    io::WriteLog(log, out);
    if (!args->quiet) {
      PrintSummary(log, wall, source == sim::DetectionSource::kFrontend ? &fe : nullptr);
      fmt::print("wrote {}\n", args->out);
    }
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
