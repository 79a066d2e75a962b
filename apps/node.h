// One drone's estimator as its own process (`swarmfuse node`, docs/nodes.md).
//
// The node replays its drone's own sensors from a log, paced by the log's
// clock (`rate` × real time), broadcasts them over DDS, takes the other
// drones' broadcasts through its receive path (transport/inbox.h), runs its
// estimator, and writes its estimates in the format of `swarmfuse run`.
//
// Every 1/tick_hz of log time, in this order:
//   1. its own measurements stamped ≤ t go to its estimator and, grouped
//      into packets, onto the bus;
//   2. the broadcasts whose delivery time has come go to its estimator;
//   3. the real-time prediction at t (every prediction_hz), from the latest
//      solve that has *finished*;
//   4. Advance(t): the solve runs now, on this thread, in real time.
// A solve that takes longer than a tick delays everything after it; the
// ticks it overran are skipped (counted as late ticks), so a slow solve
// leaves a gap in the drone's outputs instead of a fabricated estimate.
// The solver's wall-clock limit (estimator.solver.max_time_s) is real here:
// kNodeSolveLimitS when the configuration leaves it at 0 (offline replay's
// "none", which keeps a replay independent of the machine's load).
#ifndef SWARMFUSE_APPS_NODE_H_
#define SWARMFUSE_APPS_NODE_H_

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>

#include "apps/run_config.h"
#include "transport/dds_bus.h"

namespace swarmfuse::apps {

// Overrides of the run configuration's comm section, from `node` and `swarm`.
struct LinkFlags {
  std::optional<double> loss, latency_ms, jitter_ms;
};
// Sets the given values; any of them also turns the link model on.
void ApplyLinkFlags(const LinkFlags& flags, RunConfig* config);

inline constexpr double kNodeSolveLimitS = 0.2;

struct NodeOptions {
  std::filesystem::path log_dir;
  DroneId drone = 0;
  std::filesystem::path out_dir;
  RunConfig config;   // method and estimator; comm: the receive path's delay and loss
  double rate = 1.0;  // log seconds per wall-clock second
  // Wall-clock time (s since the Unix epoch) at which the log's first stamp
  // plays. Unset: now. All nodes of a swarm get the same value; a node
  // started after it joins mid-flight.
  std::optional<double> start_wall;
  // Instead: wait for this file to hold that time (`swarm` writes it once
  // every node has read its log and joined the bus, each saying so with a
  // file `ready` in its out_dir). A node started later finds it there.
  std::optional<std::filesystem::path> start_file;
  transport::DdsOptions dds;
  // The network itself loses packets (network namespaces with nftables):
  // the receive path adds latency and jitter but no loss.
  bool network_loses = false;
  // Each solve is followed by (slowdown − 1) × its duration of idling, as on
  // a board that many times slower (1: this machine).
  double compute_slowdown = 1.0;
  double tick_hz = 100.0;
  // Stay silent (no broadcasts, nothing received, no estimation) until this
  // many log seconds after the log's start: a replacement process that is
  // ready when its drone restarts (`swarm --restart-after`).
  std::optional<double> join_at_s;
  // Stop after this much log time since the log's start (unset: at its end).
  std::optional<double> duration_s;
};

// Runs until the log ends, `stop` becomes true or the estimator fails.
// Returns the exit code: 0, or 1 with the reason printed to stderr. Writes
// estimates_<drone>.csv, solves.csv and init_events.csv as it goes, and
// run.json and node.json (docs/nodes.md) at the end.
int RunNode(const NodeOptions& options, const std::atomic<bool>& stop);

// Throws ConfigError naming the option when a value cannot work.
void ValidateNodeOptions(const NodeOptions& options);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_NODE_H_
