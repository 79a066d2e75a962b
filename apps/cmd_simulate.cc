// swarmfuse simulate --scenario <name|file.yaml> --seed N --out DIR: flies a
// scenario in the simulator and writes the log.
#include <fmt/core.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "apps/commands.h"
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

void PrintSummary(const SwarmLog& log, double wall_s) {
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
  fmt::print("simulated in {:.2f} s\n", wall_s);
}

}  // namespace

void AddSimulateCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scenario;
    std::optional<uint64_t> seed;
    std::string out;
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
  cmd->add_flag("--force", args->force, "Write into --out even if it is not empty");
  cmd->add_flag("--quiet", args->quiet, "No progress bar and no summary");
  cmd->callback([args, &exit_code]() {
    const std::filesystem::path out(args->out);
    if (!OutputDirUsable(out, args->force)) {
      exit_code = 1;
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    const sim::Scenario scenario = sim::LoadScenario(args->scenario);
    const uint64_t seed = args->seed.value_or(scenario.seed);
    SwarmLog log;
    {
      ProgressBar bar("simulate", !args->quiet);
      log = sim::Simulate(scenario, seed, [&bar](double f) { bar.Update(f); });
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    io::WriteLog(log, out);
    if (!args->quiet) {
      PrintSummary(log, wall);
      fmt::print("wrote {}\n", args->out);
    }
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
