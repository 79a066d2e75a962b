// `swarmfuse swarm` end to end: real node processes over DDS on loopback
// (and in network namespaces when root), on a simulated three_drone flight.
// Accelerated (rate 5: the 57 s flight takes ~14 s) to keep CI short.
#include "apps/swarm.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>

#include "apps/run_config.h"
#include "apps/swarm_merge.h"
#include "eval/metrics.h"
#include "eval/results_io.h"
#include "io/log_writer.h"
#include "sim/simulator.h"
#include "tests/testing/dds_isolation.h"
#include "tests/testing/transport_fixtures.h"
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

// Each node's worst lag behind its schedule: a real-time estimate degrades
// when the machine is too busy for the nodes to keep up.
std::string MaxLags(const nlohmann::json& swarm) {
  std::string s;
  for (const auto& n : swarm["nodes"]) {
    s += fmt::format(" {}:{:.0f}", n["drone"].dump(), n["stats"].value("max_lag_ms", -1.0));
  }
  return s;
}

// Runs the swarm and the in-process replay on one flight and config, and
// compares their position RMSE; returns swarm.json.
nlohmann::json ExpectSwarmMatchesInProcess(const Flight& f, const fs::path& cfg,
                                           const SwarmOptions& o, double tolerance) {
  const std::atomic<bool> stop{false};
  EXPECT_EQ(RunSwarm(o, stop), 0);
  const auto swarm = Score(f, eval::ReadResults(o.out_dir));
  const auto run = Score(f, InProcess(f, cfg));
  const auto j = ReadJson(o.out_dir / "swarm.json");
  EXPECT_EQ(swarm.uninitialized_pairs, 0);
  EXPECT_NEAR(swarm.realtime.rmse_pos_m, run.realtime.rmse_pos_m,
              tolerance * run.realtime.rmse_pos_m)
      << "swarm " << swarm.realtime.rmse_pos_m << " m, run " << run.realtime.rmse_pos_m
      << " m; nodes' max lag behind schedule (ms): " << MaxLags(j);
  ExpectAllNodesClean(j);
  return j;
}

TEST(SwarmTest, NoLossMatchesTheInProcessRunWithin10Percent) {
  const Flight f = ThreeDrone("noloss");
  const fs::path cfg = WriteConfig(f, "noloss", "comm: {loss_rate: 0.0}\n");
  const auto j = ExpectSwarmMatchesInProcess(f, cfg, Options(f, cfg, "swarm"), 0.1);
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
  const auto j = ExpectSwarmMatchesInProcess(f, cfg, o, 0.2);
  // The loss really happened, where it was meant to: 30% ± 3 of each link.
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
  const fs::path cfg =
      WriteConfig(f, "kill", "comm: {loss_rate: 0.0}\nestimator: {pruning: {enabled: false}}\n");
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
  // Drone 1 leaves their windows: at the kill their keyframes held both
  // other drones; before the restart every keyframe is younger than the
  // kill (drone 1 has no VIO there, so no variable) and holds at most one.
  for (const auto& [obs, w] : x["survivor_windows_at_kill"].items()) {
    EXPECT_GT(w["variables"].get<int>(), w["keyframes"].get<int>()) << "observer " << obs;
  }
  const double kill_t = j["log_start_t"].get<double>() + x["killed_t"].get<double>();
  ASSERT_EQ(x["survivor_windows_before_restart"].size(), 2u);
  for (const auto& [obs, w] : x["survivor_windows_before_restart"].items()) {
    ASSERT_TRUE(w["oldest_keyframe_t"].is_number()) << "observer " << obs;
    EXPECT_GT(w["oldest_keyframe_t"].get<double>(), kill_t) << "observer " << obs;
    EXPECT_LE(w["variables"].get<int>(), w["keyframes"].get<int>()) << "observer " << obs;
  }
  // Restarted, it initializes both others within 10 s, and they resume
  // within 1 s (the replacement was ready and joined on time).
  ASSERT_EQ(x["restarted_node_initialized_after_s"].size(), 2u);
  for (const auto& [d, dt] : x["restarted_node_initialized_after_s"].items()) {
    EXPECT_LE(dt.get<double>(), 10.0) << "drone " << d;
  }
  EXPECT_LE(x["others_resume_after_restart_s"].get<double>(), 1.0);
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

// A stranger publishes malformed samples on the swarm's topic while it flies:
// every node counts each kind and drops it, and the flight goes on.
class Stranger {
 public:
  Stranger(int domain, const std::string& tag) : bus_(Options(domain, tag)) {
    bus_.StartReceiving([this](const transport::WireBroadcast& w) {
      std::lock_guard<std::mutex> lock(mu_);
      now_ = std::max(now_, w.t);
    });
  }
  Time Now() {
    std::lock_guard<std::mutex> lock(mu_);
    return now_;
  }
  // Each sample three times: best effort may lose one.
  void Send(const transport::WireSample& w) {
    for (int i = 0; i < 3; ++i) {
      bus_.PublishRaw(w.sample());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

 private:
  static transport::DdsOptions Options(int domain, const std::string& tag) {
    transport::DdsOptions o;
    o.domain = domain;
    o.network = transport::DdsOptions::Network::kLoopback;
    o.tag = tag;
    return o;
  }
  transport::DdsBus bus_;
  std::mutex mu_;
  Time now_ = -1e300;
};

transport::Packet Valid(DroneId sender, Time t) {
  transport::Packet p = testing::VioPacket(sender, 0, t);
  UwbRange r;
  r.t = t;
  r.from = sender;
  r.to = sender == 0 ? 2 : 0;
  r.range_m = 2.0;
  p.ranges = {r};
  Detection d;
  d.t = t;
  d.observer = sender;
  d.target = r.to;
  p.detections = {d};
  return p;
}

void SendMalformed(Stranger& s) {
  const Time now = s.Now();
  auto edit = [&](DroneId sender, Time t, const std::function<void(transport::WireSample&)>& f) {
    transport::WireSample w(Valid(sender, t));
    f(w);
    w.Relink();
    s.Send(w);
  };
  edit(9, now, [](auto&) {});                                           // unknown sender
  edit(1, now, [](auto& w) { w.mutable_sample().p[0] = NAN; });         // non-finite
  edit(1, now, [](auto& w) { w.ranges().resize(40, w.ranges()[0]); });  // oversize
  edit(1, now, [](auto& w) { w.mutable_sample().q[3] = 3.0f; });        // bad quaternion
  edit(1, now, [](auto& w) { w.detections()[0].cov[0] = -1.0f; });      // bad covariance
  edit(1, now, [](auto& w) { w.ranges()[0].range_m = -5.0f; });         // out of range
  edit(1, now, [](auto& w) { w.mutable_sample().flags = 0xff; });       // unknown flags
  edit(1, 1e300, [](auto&) {});                                         // clock skew
  edit(1, now - 2.0, [](auto&) {});  // time backwards (at 0, 2); own id at 1
  edit(0, now - 2.0, [](auto&) {});  // own id at 0; time backwards at 1, 2
}

TEST(SwarmTest, MalformedSamplesFromAStrangerAreCountedAndDroppedAndNoNodeCrashes) {
  const Flight f = ThreeDrone("stranger");
  const fs::path cfg = WriteConfig(f, "stranger", "comm: {loss_rate: 0.0}\n");
  SwarmOptions o = Options(f, cfg, "swarm");
  o.duration_s = 30.0;  // the stranger acts from 5 s on
  o.domain = 7;
  o.dds_tag = testing::UniqueDdsTag("stranger");
  const std::atomic<bool> stop{false};
  int rc = -1;
  std::thread swarm([&] { rc = RunSwarm(o, stop); });
  {
    Stranger s(o.domain, o.dds_tag);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (s.Now() < f.log.vio.front().t + 5.0 && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // (No ASSERT here: the swarm's thread must be joined.)
    EXPECT_GE(s.Now(), f.log.vio.front().t + 5.0) << "the swarm never started";
    SendMalformed(s);
    // Samples whose bytes do not decode: another layout, same type name.
    const std::string cmd = fmt::format("{} {} {} 30", DDS_STRANGER_BINARY, o.domain, o.dds_tag);
    EXPECT_EQ(std::system(cmd.c_str()), 0);
  }
  swarm.join();
  ASSERT_EQ(rc, 0);
  const auto j = ReadJson(f.dir / "swarm" / "swarm.json");
  ExpectAllNodesClean(j);
  for (const auto& n : j["nodes"]) {
    const DroneId d = n["drone"];
    const auto& rej = n["stats"]["receive"]["rejected"];
    const std::vector<std::string> common = {"unknown_drone", "time_backwards", "malformed"};
    const std::vector<std::string> content = {"non_finite",     "oversize",     "bad_quaternion",
                                              "bad_covariance", "out_of_range", "bad_flags",
                                              "clock_skew"};
    for (const auto& k : common) EXPECT_GE(rej[k].get<int>(), 1) << "drone " << d << ": " << k;
    // Drone 1 sees the content-malformed samples as claiming its own id.
    for (const auto& k : content) {
      if (d != 1) {
        EXPECT_GE(rej[k].get<int>(), 1) << "drone " << d << ": " << k;
      }
    }
    if (d != 2) {
      EXPECT_GE(rej["own_id"].get<int>(), 1) << "drone " << d;
    }
  }
  // Nothing of it reached an estimator: every pair is estimated, accurately.
  const auto swarm_eval = Score(f, eval::ReadResults(f.dir / "swarm"));
  EXPECT_EQ(swarm_eval.uninitialized_pairs, 0);
  EXPECT_LT(swarm_eval.realtime.rmse_pos_m, 0.1);
  fs::remove_all(f.dir);
}

// A solve that takes long delays the node's outputs: with every solve
// followed by 20x its time of idling (a board that much slower), ticks are
// skipped and the real-time stream has gaps. (At full speed a solve of a
// few ms leaves the 10 ms ticks intact.)
TEST(SwarmTest, SlowComputeDelaysTheOutputs) {
  const Flight f = ThreeDrone("slow");
  const fs::path cfg = WriteConfig(f, "slow", "comm: {loss_rate: 0.0}\n");
  SwarmOptions o = Options(f, cfg, "swarm");
  o.duration_s = 20.0;
  o.compute_slowdown = 20.0;
  const std::atomic<bool> stop{false};
  ASSERT_EQ(RunSwarm(o, stop), 0);
  const auto j = ReadJson(f.dir / "swarm" / "swarm.json");
  ExpectAllNodesClean(j);
  const auto r = eval::ReadResults(f.dir / "swarm");
  for (const auto& n : j["nodes"]) {
    const auto& st = n["stats"];
    std::vector<Time> ts;
    for (const auto& e : r.estimates) {
      if (e.observer == n["drone"] && e.kind == RelativeEstimate::Kind::kPrediction) {
        ts.push_back(e.t);
      }
    }
    std::sort(ts.begin(), ts.end());
    ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
    double gap = 0;
    for (size_t i = 1; i < ts.size(); ++i) gap = std::max(gap, ts[i] - ts[i - 1]);
    EXPECT_GE(st["late_ticks"].get<double>(), 0.05 * st["ticks"].get<double>())
        << "drone " << n["drone"];
    EXPECT_GE(gap, 0.1) << "drone " << n["drone"] << ": largest gap " << gap << " s";
  }
  fs::remove_all(f.dir);
}

TEST(SwarmTest, ClearErrors) {
  EXPECT_EQ(ParseKillSpec("1@20.5").drone, 1);
  EXPECT_DOUBLE_EQ(ParseKillSpec("1@20.5").t, 20.5);
  for (const char* bad : {"1", "@3", "1@", "x@3", "1@-2", "1@3s", "1@nan"}) {
    EXPECT_THROW(ParseKillSpec(bad), ConfigError) << bad;
  }
  const Flight f = ThreeDrone("errors");
  const fs::path cfg = WriteConfig(f, "errors", "comm: {loss_rate: 0.0}\n");
  SwarmOptions o = Options(f, cfg, "swarm");
  o.kills = {{7, 1.0}};
  const std::atomic<bool> stop{false};
  EXPECT_THROW(RunSwarm(o, stop), ConfigError);  // no drone 7
  o.kills.clear();
  o.rate = 0;
  EXPECT_THROW(RunSwarm(o, stop), ConfigError);
  fs::remove_all(f.dir);
}

TEST(SwarmMergeTest, APartialLastLineIsCut) {
  const fs::path p = fs::temp_directory_path() / fmt::format("swarmfuse_trim_{}.csv", getpid());
  std::ofstream(p) << "a,b\n1,2\n3,";
  TrimPartialLine(p);
  std::ifstream in(p);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "a,b\n1,2\n");
  fs::remove(p);
}

}  // namespace
}  // namespace swarmfuse::apps
