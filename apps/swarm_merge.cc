#include "apps/swarm_merge.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "eval/results_io.h"

namespace swarmfuse::apps {
namespace fs = std::filesystem;
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str(), nullptr, false);
}

struct NodeResults {
  const NodeRecord* record;
  eval::ReplayResult result;
  nlohmann::json stats;  // node.json
  std::string error;
};

NodeResults ReadNode(const NodeRecord& n) {
  NodeResults r{&n, {}, ReadJson(n.dir / "node.json"), ""};
  if (!fs::is_directory(n.dir)) {
    r.error = "no output directory";
    return r;
  }
  for (const auto& e : fs::directory_iterator(n.dir)) {
    if (e.path().extension() == ".csv") TrimPartialLine(e.path());
  }
  try {
    // A killed node never wrote its run.json.
    r.result = eval::ReadResults(n.dir, eval::ResultsCompleteness::kPartial);
  } catch (const std::exception& e) {
    r.error = e.what();  // e.g. killed before it wrote anything
  }
  return r;
}

// The survivors' windows: (variables, keyframes) of each one's last solve
// before `until`, and the time of the window's oldest keyframe. A solve
// follows every keyframe once a drone is initialized, so that keyframe is
// the one of the solve `keyframes − 1` before.
nlohmann::json Windows(const std::vector<NodeResults>& nodes, DroneId target, Time until) {
  std::map<DroneId, std::vector<const SolveStats*>> by_observer;
  for (const auto& n : nodes) {
    for (const auto& s : n.result.solves) {
      if (s.observer != target && s.t < until) by_observer[s.observer].push_back(&s);
    }
  }
  nlohmann::json j = nlohmann::json::object();
  for (auto& [obs, list] : by_observer) {
    std::sort(list.begin(), list.end(), [](auto* a, auto* b) { return a->t < b->t; });
    const SolveStats& last = *list.back();
    const long oldest = static_cast<long>(list.size()) - last.keyframes;
    j[std::to_string(obs)] = {
        {"t", last.t},
        {"variables", last.variables},
        {"keyframes", last.keyframes},
        {"oldest_keyframe_t", oldest >= 0 ? nlohmann::json(list[oldest]->t) : nullptr}};
  }
  return j;
}

// What the others did about `target` between its kill and its restart.
nlohmann::json Outage(const std::vector<NodeResults>& nodes, const SwarmSummary& s, DroneId target,
                      Time kill, Time back) {
  double last_of = -kInf, last_solve_of = -kInf, resume = kInf;
  std::map<std::pair<DroneId, DroneId>, std::vector<Time>> survivors;
  for (const auto& n : nodes) {
    for (const auto& e : n.result.estimates) {
      if (e.observer == target) continue;
      const bool during = e.t >= kill && e.t < back;
      if (e.target == target) {
        if (during) last_of = std::max(last_of, e.t);
        if (during && e.kind == RelativeEstimate::Kind::kSolve) {
          last_solve_of = std::max(last_solve_of, e.t);
        }
        if (e.t >= back) resume = std::min(resume, e.t);
      } else if (during && e.kind == RelativeEstimate::Kind::kPrediction) {
        survivors[{e.observer, e.target}].push_back(e.t);
      }
    }
  }
  double gap = 0, coverage = survivors.empty() ? 0.0 : 1.0;
  const double end = std::isfinite(back) ? back : s.log_start + s.log_duration_s;
  for (auto& [pair, ts] : survivors) {
    std::sort(ts.begin(), ts.end());
    for (size_t i = 1; i < ts.size(); ++i) gap = std::max(gap, ts[i] - ts[i - 1]);
    coverage = std::min(coverage, ts.size() / std::max(1e-9, (end - kill) * s.prediction_hz));
  }
  auto rel = [](double t, double from) {
    return std::isfinite(t) ? nlohmann::json(t - from) : nlohmann::json(nullptr);
  };
  return {{"others_last_estimate_after_kill_s", rel(last_of, kill)},
          {"others_last_solve_output_after_kill_s", rel(last_solve_of, kill)},
          {"others_resume_after_restart_s", rel(resume, back)},
          {"survivors_pairs", survivors.size()},
          {"survivors_max_gap_s", gap},
          {"survivors_min_coverage", coverage}};
}

// One kill of `target` at t_kill, restarted at t_restart (infinite: never),
// both in seconds after the log's start.
nlohmann::json Failure(const std::vector<NodeResults>& nodes, const SwarmSummary& s, DroneId target,
                       double t_kill, double t_restart) {
  const Time kill = s.log_start + t_kill, back = s.log_start + t_restart;
  nlohmann::json j = Outage(nodes, s, target, kill, back);
  j["drone"] = target;
  j["killed_t"] = t_kill;
  j["restarted_t"] = std::isfinite(t_restart) ? nlohmann::json(t_restart) : nullptr;
  j["survivor_windows_at_kill"] = Windows(nodes, target, kill);
  j["survivor_windows_before_restart"] = Windows(nodes, target, std::min(back, 1e300));
  nlohmann::json reinit = nlohmann::json::object();
  for (const auto& n : nodes) {
    if (n.record->drone != target) continue;
    for (const auto& e : n.result.init_events) {
      const std::string k = std::to_string(e.target);
      if (e.t >= back && !reinit.contains(k)) reinit[k] = e.t - back;
    }
  }
  j["restarted_node_initialized_after_s"] = reinit;
  return j;
}

nlohmann::json Failures(const std::vector<NodeResults>& nodes, const SwarmSummary& s) {
  nlohmann::json out = nlohmann::json::array();
  for (size_t i = 0; i < s.timeline.size(); ++i) {
    const auto& ev = s.timeline[i];
    if (ev["event"] != "killed") continue;
    const DroneId d = ev["drone"].get<DroneId>();
    double restart = kInf;
    for (size_t k = i + 1; k < s.timeline.size(); ++k) {
      if (s.timeline[k]["event"] == "restarted" && s.timeline[k]["drone"] == d) {
        restart = s.timeline[k]["t"].get<double>();
        break;
      }
    }
    out.push_back(Failure(nodes, s, d, ev["t"].get<double>(), restart));
  }
  return out;
}

nlohmann::json NodeJson(const NodeResults& n) {
  return {{"drone", n.record->drone},
          {"incarnation", n.record->incarnation},
          {"dir", n.record->dir.string()},
          {"killed", n.record->killed},
          {"exit_code", n.record->exit_code},
          {"estimates", n.result.estimates.size()},
          {"read_error", n.error},
          {"stats", n.stats}};
}

}  // namespace

void TrimPartialLine(const fs::path& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec || size == 0) return;
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t nl = text.rfind('\n');
  const size_t keep = nl == std::string::npos ? 0 : nl + 1;
  if (keep < text.size()) fs::resize_file(path, keep, ec);
}

nlohmann::json MergeSwarmResults(const SwarmSummary& s, const fs::path& out) {
  std::vector<NodeResults> nodes;
  for (const auto& n : s.nodes) nodes.push_back(ReadNode(n));
  eval::ReplayResult merged;
  merged.wall_s = s.wall_s;
  merged.log_duration_s = s.log_duration_s;
  for (const auto& n : nodes) {
    const auto& r = n.result;
    merged.estimates.insert(merged.estimates.end(), r.estimates.begin(), r.estimates.end());
    merged.solves.insert(merged.solves.end(), r.solves.begin(), r.solves.end());
    merged.init_events.insert(merged.init_events.end(), r.init_events.begin(), r.init_events.end());
    merged.health_events.insert(merged.health_events.end(), r.health_events.begin(),
                                r.health_events.end());
    const nlohmann::json run = ReadJson(n.record->dir / "run.json");
    if (run.is_object()) {
      merged.messages_sent += run.value("messages_sent", size_t{0});
      merged.messages_lost += run.value("messages_lost", size_t{0});
    }
  }
  eval::WriteResults(merged, s.method, out);
  nlohmann::json j;
  j["settings"] = s.settings;
  j["log_start_t"] = s.log_start;
  j["log_duration_s"] = s.log_duration_s;
  j["wall_s"] = s.wall_s;
  j["timeline"] = s.timeline;
  j["nodes"] = nlohmann::json::array();
  for (const auto& n : nodes) j["nodes"].push_back(NodeJson(n));
  nlohmann::json wire = nlohmann::json::object();
  for (const auto& [d, c] : s.wire) {
    const double per_s = s.log_duration_s > 0 ? 1.0 / s.log_duration_s : 0.0;
    wire[std::to_string(d)] = {{"tx_bytes", c.tx_bytes},
                               {"tx_packets", c.tx_packets},
                               {"rx_bytes", c.rx_bytes},
                               {"rx_packets", c.rx_packets},
                               {"tx_bytes_per_log_s", c.tx_bytes * per_s},
                               {"tx_packets_per_log_s", c.tx_packets * per_s}};
  }
  j["wire"] = wire;
  j["failures"] = Failures(nodes, s);
  std::ofstream f(out / "swarm.json");
  f << j.dump(2) << "\n";
  return j;
}

}  // namespace swarmfuse::apps
