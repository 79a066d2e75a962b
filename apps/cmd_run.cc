#include <fmt/core.h>

#include <algorithm>
#include <filesystem>

#include "apps/commands.h"
#include "apps/options_table.h"
#include "apps/progress_bar.h"
#include "apps/provenance.h"
#include "apps/run_config.h"
#include "eval/results_io.h"
#include "io/log_reader.h"

namespace swarmfuse::apps {
namespace {

// The faults the estimators noticed, as warnings (all in health_events.csv).
void PrintHealthEvents(const std::vector<HealthEvent>& events) {
  constexpr size_t kShown = 10;
  for (size_t i = 0; i < std::min(events.size(), kShown); ++i) {
    const HealthEvent& e = events[i];
    fmt::print(stderr, "warning: t={:.2f} s, drone {}: {}\n", e.t, e.observer, e.message);
  }
  if (events.size() > kShown) {
    fmt::print(stderr, "warning: {} more health events in health_events.csv\n",
               events.size() - kShown);
  }
}

}  // namespace

void AddRunCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "run", "Replay a log through one estimator per drone and write the estimates");
  auto log_dir = std::make_shared<std::string>();
  auto config_path = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  auto preset = std::make_shared<std::string>("proposed");
  cmd->add_option("--log", *log_dir, "Swarm log directory")->required();
  cmd->add_option("--config", *config_path, "Run configuration YAML (docs/estimator-config.md)");
  cmd->add_option("--preset", *preset,
                  "Starting configuration: proposed, paper, no_uwb, no_detection, vio_only, ekf")
      ->capture_default_str();
  cmd->add_option("--out", *out_dir, "Results directory (absent or empty, unless --force)")
      ->required();
  auto force = std::make_shared<bool>(false);
  cmd->add_flag("--force", *force, "Write into --out even if it is not empty");
  cmd->callback([=, &exit_code]() {
    if (!OutputDirUsable(*out_dir, *force)) {
      exit_code = 1;
      return;
    }
    RunConfig config = PresetConfig(*preset);
    if (!config_path->empty()) config = LoadRunConfig(*config_path, config);
    const SwarmLog log = io::ReadLog(*log_dir);
    ProgressBar bar("run");
    const eval::ReplayResult result = RunMethod(log, config, [&bar](double f) { bar.Update(f); });
    bar.Finish();
    eval::WriteResults(result, config.method, *out_dir);
    WriteProvenance(*out_dir, {"run", *log_dir, &log.meta, config.method, *preset, *config_path,
                               OptionsYaml(config)});
    size_t solves = result.solves.size();
    fmt::print("{}: {} drones, {:.1f} s of log replayed in {:.1f} s ({:.1f}x real time)\n",
               config.method, log.meta.drones.size(), result.log_duration_s, result.wall_s,
               result.log_duration_s / std::max(1e-9, result.wall_s));
    fmt::print("  {} solves, {} estimates, {} initializations, {}/{} broadcasts lost\n", solves,
               result.estimates.size(), result.init_events.size(), result.messages_lost,
               result.messages_sent);
    for (const auto& e : result.init_events) {
      fmt::print("  t={:.2f} s: drone {} {}initialized drone {} (normalized cost {:.2f})\n", e.t,
                 e.observer, e.reinit ? "re-" : "", e.target, e.normalized_cost);
    }
    PrintHealthEvents(result.health_events);
    if (config.oracle.any()) {
      fmt::print("  oracle (ground truth given to the estimators): {}\n",
                 OracleLabel(config.oracle));
    }
    fmt::print("  results written to {}\n", *out_dir);
    const size_t relative = std::count_if(result.estimates.begin(), result.estimates.end(),
                                          [](const auto& e) { return e.target != e.observer; });
    if (relative == 0) {
      // A run that estimated nothing is not a result, whatever the cause.
      fmt::print(stderr,
                 "error: no drone estimated another drone ({:.1f} s of log, {} initializations); "
                 "see `swarmfuse check --log {}` and docs/estimator-config.md (init)\n",
                 result.log_duration_s, result.init_events.size(), *log_dir);
      exit_code = 1;
      return;
    }
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
