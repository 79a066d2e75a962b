#include <fmt/core.h>

#include <csignal>
#include <cstdlib>

#include "apps/commands.h"
#include "apps/node.h"
#include "apps/run_config.h"

namespace swarmfuse::apps {
namespace {

// Set by SIGINT/SIGTERM: the node finishes its tick, writes its results and
// exits 0. (A signal handler can only reach static storage.)
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

int DefaultDomain() {
  const char* env = std::getenv("ROS_DOMAIN_ID");
  return env && *env ? std::atoi(env) : 0;
}

}  // namespace

// Shared by `node` and `swarm`: the options that reach each node.
void AddLinkOptions(CLI::App* cmd, LinkFlags* f) {
  cmd->add_option("--loss", f->loss, "Packet loss per link, 0..1 (overrides comm.loss_rate)");
  cmd->add_option("--latency-ms", f->latency_ms, "Added latency (overrides comm.latency_ms)");
  cmd->add_option("--jitter-ms", f->jitter_ms, "Added jitter (overrides comm.jitter_ms)");
}

void AddNodeCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "node", "Run one drone's estimator as its own process, over DDS (docs/nodes.md)");
  struct Flags {
    std::string log, out, config, preset = "proposed", network = "default", tag;
    DroneId drone = 0;
    double rate = 1.0, slowdown = 1.0;
    std::optional<double> start_at, duration, join_at;
    std::string start_file;
    int domain = DefaultDomain();
    bool network_loses = false;
    LinkFlags link;
  };
  auto f = std::make_shared<Flags>();
  cmd->add_option("--log", f->log, "Swarm log directory (this drone's sensors)")->required();
  cmd->add_option("--drone", f->drone, "This node's drone id")->required();
  cmd->add_option("--out", f->out, "Results directory of this node")->required();
  cmd->add_option("--config", f->config, "Run configuration YAML (docs/estimator-config.md)");
  cmd->add_option("--preset", f->preset, "Starting configuration (as for `run`)")
      ->capture_default_str();
  cmd->add_option("--rate", f->rate, "Log seconds per wall-clock second")->capture_default_str();
  cmd->add_option("--start-at", f->start_at,
                  "Wall-clock time (s since the epoch) at which the log starts; default now");
  cmd->add_option("--start-file", f->start_file,
                  "Wait for this file to hold --start-at's value (written by `swarm`)")
      ->excludes("--start-at");
  cmd->add_option("--duration", f->duration, "Stop after this many log seconds");
  cmd->add_option("--join-at", f->join_at,
                  "Stay silent until this many log seconds after the log's start");
  cmd->add_option("--domain", f->domain, "DDS domain id (default: $ROS_DOMAIN_ID or 0)");
  cmd->add_option("--network", f->network,
                  "loopback (this machine only) or default (CYCLONEDDS_URI / Cyclone's choice)")
      ->capture_default_str();
  cmd->add_option("--dds-tag", f->tag, "Discovery tag: only nodes with the same tag match");
  cmd->add_flag("--network-loses", f->network_loses,
                "The network loses packets itself: the receive path adds no loss");
  cmd->add_option("--compute-slowdown", f->slowdown,
                  "Idle (F-1) x each solve's time after it, as on a board F times slower")
      ->capture_default_str();
  AddLinkOptions(cmd, &f->link);
  cmd->callback([f, &exit_code]() {
    NodeOptions o;
    o.config = PresetConfig(f->preset);
    if (!f->config.empty()) o.config = LoadRunConfig(f->config, o.config);
    ApplyLinkFlags(f->link, &o.config);
    o.log_dir = f->log;
    o.drone = f->drone;
    o.out_dir = f->out;
    o.rate = f->rate;
    o.start_wall = f->start_at;
    if (!f->start_file.empty()) o.start_file = f->start_file;
    o.duration_s = f->duration;
    o.join_at_s = f->join_at;
    o.dds.domain = f->domain;
    o.dds.network = transport::ParseNetwork(f->network);
    o.dds.tag = f->tag;
    o.network_loses = f->network_loses;
    o.compute_slowdown = f->slowdown;
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    exit_code = RunNode(o, g_stop);
  });
}

}  // namespace swarmfuse::apps
