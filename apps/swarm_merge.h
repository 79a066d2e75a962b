// The end of `swarmfuse swarm`: the nodes' outputs merged into one results
// directory that `swarmfuse eval` reads, and swarm.json (docs/nodes.md).
#ifndef SWARMFUSE_APPS_SWARM_MERGE_H_
#define SWARMFUSE_APPS_SWARM_MERGE_H_

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/types.h"
#include "transport/netns.h"

namespace swarmfuse::apps {

struct NodeRecord {
  DroneId drone = 0;
  int incarnation = 0;
  std::filesystem::path dir;
  bool killed = false;
  int exit_code = -1;
};

struct SwarmSummary {
  std::string method;
  Time log_start = 0;
  double log_duration_s = 0, wall_s = 0;
  double prediction_hz = 100.0;
  std::vector<NodeRecord> nodes;
  std::map<DroneId, transport::InterfaceCounters> wire;  // with --netns
  nlohmann::json timeline = nlohmann::json::array();     // {t, event, drone, incarnation}
  nlohmann::json settings;
};

// Cuts a file after its last newline: what a killed writer may leave.
void TrimPartialLine(const std::filesystem::path& path);

// Reads every node's directory (a killed node's up to its last complete
// line), writes the merged estimates_<k>.csv, solves.csv, init_events.csv
// and run.json to `out`, and swarm.json with the timeline, each node's
// node.json, the bytes on the wire and, for each kill, when the others
// stopped and resumed estimating the drone and when its new process
// initialized them. Returns swarm.json's content.
nlohmann::json MergeSwarmResults(const SwarmSummary& summary, const std::filesystem::path& out);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_SWARM_MERGE_H_
