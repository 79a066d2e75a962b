#include <fmt/core.h>

#include <csignal>

#include "apps/commands.h"
#include "apps/options_table.h"
#include "apps/provenance.h"
#include "apps/run_config.h"
#include "apps/swarm.h"

namespace swarmfuse::apps {
namespace {

// SIGINT/SIGTERM: the nodes are stopped, their results merged and the
// namespaces removed. (A signal handler can only reach static storage.)
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

}  // namespace

void AddSwarmCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "swarm",
      "Run one node process per drone of a log on this machine, supervised (docs/nodes.md)");
  struct Flags {
    SwarmOptions o;
    std::vector<std::string> kills;
    std::string log, out;
  };
  auto f = std::make_shared<Flags>();
  cmd->add_option("--log", f->log, "Swarm log directory")->required();
  cmd->add_option("--out", f->out, "Results directory (read by `swarmfuse eval`)")->required();
  cmd->add_option("--config", f->o.config_path, "Run configuration YAML, given to every node");
  cmd->add_option("--preset", f->o.preset, "Starting configuration (as for `run`)")
      ->capture_default_str();
  cmd->add_option("--rate", f->o.rate, "Log seconds per wall-clock second")->capture_default_str();
  cmd->add_flag("--netns", f->o.netns,
                "Each node in its own network namespace; nftables loses the packets (root)");
  cmd->add_option("--kill", f->kills, "Kill a node: DRONE@T, T seconds after the log's start");
  cmd->add_option("--restart-after", f->o.restart_after_s,
                  "Restart each killed node this many log seconds later");
  cmd->add_option("--compute-slowdown", f->o.compute_slowdown,
                  "Every node idles (F-1) x each solve's time after it")
      ->capture_default_str();
  cmd->add_option("--duration", f->o.duration_s, "Stop after this many log seconds");
  cmd->add_option("--domain", f->o.domain, "DDS domain id (default: picked per run)");
  cmd->add_flag("--quiet", f->o.quiet, "No timeline or progress output");
  AddLinkOptions(cmd, &f->o.link);
  cmd->callback([f, &exit_code]() {
    SwarmOptions o = f->o;
    o.log_dir = f->log;
    o.out_dir = f->out;
    for (const auto& k : f->kills) o.kills.push_back(ParseKillSpec(k));
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    exit_code = RunSwarm(o, g_stop);
    if (exit_code == 0) {
      const RunConfig config = SwarmRunConfig(o);
      WriteProvenance(o.out_dir, {"swarm", o.log_dir, nullptr, config.method, o.preset,
                                  o.config_path, OptionsYaml(config)});
    }
    if (exit_code == 0 && !o.quiet) fmt::print("  results written to {}\n", o.out_dir.string());
  });
}

}  // namespace swarmfuse::apps
