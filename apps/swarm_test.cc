// `swarmfuse swarm` end to end: real node processes over DDS on loopback
// (and in network namespaces when root), on a simulated three_drone flight.
// Accelerated (rate 5: the 57 s flight takes ~14 s) to keep CI short.
#include "apps/swarm.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <thread>

#include "apps/run_config.h"
#include "apps/swarm_merge.h"
#include "eval/metrics.h"
#include "eval/results_io.h"
#include "io/log_writer.h"
#include "sim/simulator.h"
#include "tests/testing/dds_isolation.h"
#include "transport/dds_bus.h"
#include "transport/log_clock.h"
#include "transport/netns.h"

namespace swarmfuse::apps {
namespace {
namespace fs = std::filesystem;

constexpr uint64_t kSeed = 11;
constexpr double kRate = 5.0;

struct Flight {
  fs::path dir;
  fs::path log_dir;
  SwarmLog log;
};

Flight ThreeDrone(const std::string& name) {
  Flight f;
  f.dir = fs::temp_directory_path() / fmt::format("swarmfuse_{}_{}", name, getpid());
  fs::remove_all(f.dir);
  f.log_dir = f.dir / "log";
  f.log = sim::SimulateScenario("three_drone", kSeed);
  io::WriteLog(f.log, f.log_dir);
  return f;
}

fs::path WriteConfig(const Flight& f, const std::string& name, const std::string& yaml) {
  const fs::path p = f.dir / (name + ".yaml");
  std::ofstream(p) << yaml;
  return p;
}

SwarmOptions Options(const Flight& f, const fs::path& config, const std::string& out) {
  SwarmOptions o;
  o.log_dir = f.log_dir;
  o.out_dir = f.dir / out;
  o.config_path = config.string();
  o.rate = kRate;
  o.quiet = true;
  o.node_binary = SWARMFUSE_BINARY;
  return o;
}

eval::EvalReport Score(const Flight& f, const eval::ReplayResult& r) {
  return eval::Evaluate(f.log, r);
}

eval::ReplayResult InProcess(const Flight& f, const fs::path& config) {
  return RunMethod(f.log, LoadRunConfig(config, PresetConfig("proposed")));
}

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

void ExpectAllNodesClean(const nlohmann::json& swarm) {
  for (const auto& n : swarm["nodes"]) {
    if (n["killed"].get<bool>()) continue;
    EXPECT_EQ(n["exit_code"], 0) << n["dir"];
    EXPECT_EQ(n["stats"]["error"], "") << n["dir"];
  }
}

TEST(SwarmTest, NoLossMatchesTheInProcessRunWithin10Percent) {
  const Flight f = ThreeDrone("noloss");
  const fs::path cfg = WriteConfig(f, "noloss", "comm: {loss_rate: 0.0}\n");
  const std::atomic<bool> stop{false};
  ASSERT_EQ(RunSwarm(Options(f, cfg, "swarm"), stop), 0);
  const auto swarm = Score(f, eval::ReadResults(f.dir / "swarm"));
  const auto run = Score(f, InProcess(f, cfg));
  ASSERT_EQ(swarm.uninitialized_pairs, 0);
  EXPECT_NEAR(swarm.realtime.rmse_pos_m, run.realtime.rmse_pos_m, 0.1 * run.realtime.rmse_pos_m)
      << "swarm " << swarm.realtime.rmse_pos_m << " m, run " << run.realtime.rmse_pos_m << " m";
  const auto j = ReadJson(f.dir / "swarm" / "swarm.json");
  ExpectAllNodesClean(j);
  for (const auto& n : j["nodes"]) {
    EXPECT_EQ(n["stats"]["receive"]["rejected_total"], 0);
    EXPECT_EQ(n["stats"]["receive"]["senders"].size(), 2u);
  }
  fs::remove_all(f.dir);
}

// The RMSE with `loss` on every link (nftables in namespaces, or the receive
// path on loopback) against the in-process replay at the same loss rate.
void ExpectLossMatchesInProcess(bool netns) {
  const Flight f = ThreeDrone(netns ? "loss_ns" : "loss_lo");
  const fs::path cfg = WriteConfig(f, "loss", "comm: {loss_rate: 0.3}\n");
  SwarmOptions o = Options(f, cfg, "swarm");
  o.netns = netns;
  const std::atomic<bool> stop{false};
  ASSERT_EQ(RunSwarm(o, stop), 0);
  const auto swarm = Score(f, eval::ReadResults(f.dir / "swarm"));
  const auto run = Score(f, InProcess(f, cfg));
  ASSERT_EQ(swarm.uninitialized_pairs, 0);
  EXPECT_NEAR(swarm.realtime.rmse_pos_m, run.realtime.rmse_pos_m, 0.2 * run.realtime.rmse_pos_m)
      << "swarm " << swarm.realtime.rmse_pos_m << " m, run " << run.realtime.rmse_pos_m << " m";
  // The loss really happened, where it was meant to: 30% ± 3 of each link.
  const auto j = ReadJson(f.dir / "swarm" / "swarm.json");
  ExpectAllNodesClean(j);
  for (const auto& n : j["nodes"]) {
    for (const auto& [from, s] : n["stats"]["receive"]["senders"].items()) {
      const double sent = s["packets"].get<double>() + s["seq_gaps"].get<double>();
      const double lost = (netns ? s["seq_gaps"] : s["stage_lost"]).get<double>();
      EXPECT_NEAR(lost / sent, 0.3, 0.03) << "link " << from << " → " << n["drone"];
    }
  }
  fs::remove_all(f.dir);
}

TEST(SwarmTest, LossOnLoopbackMatchesTheInProcessFigureWithin20Percent) {
  ExpectLossMatchesInProcess(false);
}

TEST(SwarmTest, LossFromNftablesInNamespacesMatchesTheInProcessFigureWithin20Percent) {
  const std::string why = transport::NetnsSwarm::Unavailable();
  if (!why.empty()) GTEST_SKIP() << "skipped: " << why;
  ExpectLossMatchesInProcess(true);
  // Nothing is left behind.
  std::string left;
  if (FILE* p = popen("ip netns list", "r")) {
    char buf[256];
    while (fgets(buf, sizeof buf, p)) left += buf;
    pclose(p);
  }
  EXPECT_EQ(left.find(fmt::format("sf{}", getpid())), std::string::npos) << left;
}

// Only the estimates at or after t whose observer or target is `drone`.
eval::ReplayResult Involving(eval::ReplayResult r, DroneId drone, Time t) {
  auto& e = r.estimates;
  e.erase(std::remove_if(e.begin(), e.end(),
                         [&](const RelativeEstimate& x) {
                           return x.t < t || (x.observer != drone && x.target != drone);
                         }),
          e.end());
  return r;
}

// Drone 1 is killed 10 s into the flight and restarted 30 s later.
TEST(SwarmTest, AKilledNodeIsDroppedByTheOthersThenReinitializesAndIsTrackedAgain) {
  const Flight f = ThreeDrone("kill");
  // Pruning off: then a window's free variables are one per other drone
  // per keyframe, so they show which drones it holds.
  const fs::path cfg = WriteConfig(
      f, "kill", "comm: {loss_rate: 0.0}\nestimator: {pruning: {enabled: false}}\n");
  SwarmOptions o = Options(f, cfg, "swarm");
  o.kills = {{1, 10.0}};
  o.restart_after_s = 30.0;
  const std::atomic<bool> stop{false};
  ASSERT_EQ(RunSwarm(o, stop), 0);
  const auto j = ReadJson(f.dir / "swarm" / "swarm.json");
  ExpectAllNodesClean(j);
  ASSERT_EQ(j["failures"].size(), 1u);
  const auto& x = j["failures"][0];
  // The others stop estimating drone 1 at once (their prediction runs on
  // its VIO for max_prediction_extrapolation_s = 0.3 s), and keep
  // estimating each other through the outage.
  EXPECT_LE(x["others_last_estimate_after_kill_s"].get<double>(), 1.0);
  EXPECT_EQ(x["survivors_pairs"], 2);
  EXPECT_GE(x["survivors_min_coverage"].get<double>(), 0.9);
  // Drone 1 leaves their windows: at the kill each keyframe held both other
  // drones, before the restart only one.
  for (const auto& [obs, w] : x["survivor_windows_at_kill"].items()) {
    EXPECT_GT(w["variables"].get<int>(), w["keyframes"].get<int>()) << "observer " << obs;
  }
  ASSERT_EQ(x["survivor_windows_before_restart"].size(), 2u);
  for (const auto& [obs, w] : x["survivor_windows_before_restart"].items()) {
    EXPECT_EQ(w["variables"], w["keyframes"]) << "observer " << obs;
  }
  // Restarted, it initializes both others within 10 s, and they resume.
  ASSERT_EQ(x["restarted_node_initialized_after_s"].size(), 2u);
  for (const auto& [d, dt] : x["restarted_node_initialized_after_s"].items()) {
    EXPECT_LE(dt.get<double>(), 10.0) << "drone " << d;
  }
  EXPECT_LE(x["others_resume_after_restart_s"].get<double>(), 5.0);
  // Tracked again: from 10 s after the restart, the estimates involving
  // drone 1 are as accurate as in an in-process run without the failure
  // (within 2x).
  const Time from = f.log.vio.front().t + 50.0;
  const auto swarm = Score(f, Involving(eval::ReadResults(f.dir / "swarm"), 1, from));
  const auto clean = Score(f, Involving(InProcess(f, cfg), 1, from));
  ASSERT_GT(swarm.realtime.n, 0u);
  EXPECT_LE(swarm.realtime.rmse_pos_m, 2.0 * clean.realtime.rmse_pos_m)
      << "after the restart " << swarm.realtime.rmse_pos_m << " m, clean "
      << clean.realtime.rmse_pos_m << " m";
  fs::remove_all(f.dir);
}

}  // namespace
}  // namespace swarmfuse::apps
