// `swarmfuse swarm`: one `swarmfuse node` process per drone of a log, on this
// machine, supervised (docs/nodes.md).
//
// All nodes share one log clock: once every node has read its log and
// joined the bus, the swarm writes one wall-clock start for all, a second
// later so that DDS discovery is done when the log starts.
// Without `netns`, they talk over loopback and each node's receive path
// applies the configured loss; with it, each node runs in its own network
// namespace (transport/netns.h) and nftables loses the packets. Either way
// the receive path adds the configured latency and jitter.
//
// A kill (`--kill DRONE@T`) sends SIGKILL to that node at T seconds after
// the log's start, as a crash would; with `restart_after_s` a new process
// for the drone starts that much log time later and joins the flight where
// it is. Each process writes into <out>/nodes/<drone>.<incarnation>/; at the
// end the swarm merges them into <out> in the format of `swarmfuse run`,
// and writes <out>/swarm.json: the timeline, each node's counters and the
// bytes each drone put on the wire.
#ifndef SWARMFUSE_APPS_SWARM_H_
#define SWARMFUSE_APPS_SWARM_H_

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "apps/node.h"
#include "core/types.h"

namespace swarmfuse::apps {

struct KillSpec {
  DroneId drone = 0;
  double t = 0.0;  // seconds after the log's first stamp
};
// Parses "DRONE@T" ("1@20.5"); throws ConfigError otherwise.
KillSpec ParseKillSpec(const std::string& s);

struct SwarmOptions {
  std::filesystem::path log_dir, out_dir;
  std::string config_path;  // as for `run`; empty: the preset alone
  std::string preset = "proposed";
  LinkFlags link;  // overrides of the config's comm section
  double rate = 1.0;
  bool netns = false;
  std::vector<KillSpec> kills;
  std::optional<double> restart_after_s;  // log seconds; unset: no restart
  double compute_slowdown = 1.0;
  std::optional<double> duration_s;
  int domain = -1;          // DDS domain id; < 0: picked from the process id
  std::string dds_tag;      // discovery tag; empty: unique to this run
  std::string node_binary;  // default: this executable
  double startup_s = 2.0;   // wall seconds from launch to the log's start
  bool quiet = false;
};

// The run configuration every node runs with: the preset, the config file
// and the link flags.
RunConfig SwarmRunConfig(const SwarmOptions& options);

// Returns 0 when every node (but the killed ones) exited 0.
int RunSwarm(const SwarmOptions& options, const std::atomic<bool>& stop);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_SWARM_H_
