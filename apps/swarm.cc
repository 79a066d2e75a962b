#include "apps/swarm.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "apps/progress_bar.h"
#include "apps/run_config.h"
#include "apps/swarm_merge.h"
#include "eval/replay.h"
#include "io/log_reader.h"
#include "transport/log_clock.h"
#include "transport/netns.h"

extern char** environ;

namespace swarmfuse::apps {
namespace fs = std::filesystem;

KillSpec ParseKillSpec(const std::string& s) {
  const size_t at = s.find('@');
  KillSpec k;
  try {
    if (at == std::string::npos) throw std::invalid_argument("no @");
    size_t used = 0;
    k.drone = std::stoi(s.substr(0, at), &used);
    if (used != at) throw std::invalid_argument("drone");
    k.t = std::stod(s.substr(at + 1), &used);
    if (used != s.size() - at - 1 || !std::isfinite(k.t) || k.t < 0) {
      throw std::invalid_argument("time");
    }
  } catch (const std::exception&) {
    throw ConfigError("--kill '" + s + "': expected DRONE@T, T seconds after the log's start");
  }
  return k;
}

namespace {

struct Incarnation {
  DroneId drone = 0;
  int index = 0;
  pid_t pid = -1;
  fs::path dir;
  bool running = false, killed = false;
  int exit_code = -1;
};

class Supervisor {
 public:
  Supervisor(const SwarmOptions& o, const SwarmLog& log, const RunConfig& config)
      : o_(o), log_(log), config_(config) {
    const auto all = eval::BroadcastsOf(log);
    if (all.empty()) throw ConfigError(o.log_dir.string() + ": the log holds no measurements");
    t0_ = all.front().t;
    t1_ = all.back().t;
    if (o.duration_s) t1_ = std::min(t1_, t0_ + *o.duration_s);
    for (const auto& k : o.kills) {
      if (std::find(log.meta.drones.begin(), log.meta.drones.end(), k.drone) ==
          log.meta.drones.end()) {
        throw ConfigError(
            fmt::format("--kill {}@{}: no drone {} in the log", k.drone, k.t, k.drone));
      }
    }
    domain_ = o.domain >= 0 ? o.domain : 100 + static_cast<int>(getpid() % 100);
    tag_ = !o.dds_tag.empty()
               ? o.dds_tag
               : fmt::format("swarm-{}-{}", getpid(),
                             static_cast<long long>(transport::WallNow() * 1000) % 100000000);
    binary_ = o.node_binary.empty() ? fs::read_symlink("/proc/self/exe").string() : o.node_binary;
    for (char** e = environ; *e; ++e) {
      if (std::string(*e).rfind("CYCLONEDDS_URI=", 0) != 0) env_.push_back(*e);
    }
  }

  int Run(const std::atomic<bool>& stop);

 private:
  std::vector<std::string> NodeArgs(DroneId d, const fs::path& dir,
                                    std::optional<double> join_t) const;
  // A node for drone d; with join_t, a replacement that reads its log now
  // and stays silent until join_t (seconds after the log's start).
  void Launch(DroneId d, std::optional<double> join_t = std::nullopt);
  void Kill(DroneId d);
  int Incarnations(DroneId d) const {
    return static_cast<int>(
        std::count_if(nodes_.begin(), nodes_.end(), [d](const auto& n) { return n.drone == d; }));
  }
  void Reap();
  void Event(const std::string& what, DroneId d, int incarnation,
             double wall = transport::WallNow());
  bool WaitUntilReady(const std::atomic<bool>& stop);
  double LogNow() const { return clock_->Now() - t0_; }
  int Finish(bool interrupted, bool timed_out);

  const SwarmOptions& o_;
  const SwarmLog& log_;
  RunConfig config_;
  Time t0_ = 0, t1_ = 0;
  int domain_ = 0;
  std::string tag_, binary_;
  std::vector<std::string> env_;
  std::unique_ptr<transport::LogClock> clock_;
  fs::path start_file_;
  struct EarlyEvent {
    std::string what;
    DroneId drone;
    int incarnation;
    double wall;
  };
  std::vector<EarlyEvent> early_;
  std::unique_ptr<transport::NetnsSwarm> net_;
  std::vector<Incarnation> nodes_;
  nlohmann::json timeline_ = nlohmann::json::array();
  std::chrono::steady_clock::time_point wall0_;
};

std::vector<std::string> Supervisor::NodeArgs(DroneId d, const fs::path& dir,
                                              std::optional<double> join_t) const {
  std::vector<std::string> a = {binary_,
                                "node",
                                "--log",
                                fs::absolute(o_.log_dir).string(),
                                "--drone",
                                std::to_string(d),
                                "--out",
                                dir.string(),
                                "--preset",
                                o_.preset,
                                "--rate",
                                fmt::format("{}", o_.rate),
                                "--start-file",
                                start_file_.string(),
                                "--domain",
                                std::to_string(domain_),
                                "--network",
                                o_.netns ? "default" : "loopback",
                                "--dds-tag",
                                tag_,
                                "--compute-slowdown",
                                fmt::format("{}", o_.compute_slowdown)};
  if (!o_.config_path.empty()) {
    a.insert(a.end(), {"--config", fs::absolute(o_.config_path).string()});
  }
  if (o_.link.loss) a.insert(a.end(), {"--loss", fmt::format("{}", *o_.link.loss)});
  if (o_.link.latency_ms) {
    a.insert(a.end(), {"--latency-ms", fmt::format("{}", *o_.link.latency_ms)});
  }
  if (o_.link.jitter_ms) a.insert(a.end(), {"--jitter-ms", fmt::format("{}", *o_.link.jitter_ms)});
  if (o_.netns) a.push_back("--network-loses");
  if (o_.duration_s) a.insert(a.end(), {"--duration", fmt::format("{}", *o_.duration_s)});
  if (join_t) a.insert(a.end(), {"--join-at", fmt::format("{}", *join_t)});
  return a;
}

void Supervisor::Event(const std::string& what, DroneId d, int incarnation, double wall) {
  // Before the clock is set (nodes starting), times are counted back from it later.
  if (!clock_) {
    early_.push_back({what, d, incarnation, wall});
    return;
  }
  const double t = clock_->At(wall) - t0_;
  timeline_.push_back({{"t", t}, {"event", what}, {"drone", d}, {"incarnation", incarnation}});
  if (!o_.quiet) fmt::print("  t={:7.2f} s: drone {} {} (process {})\n", t, d, what, incarnation);
}

void Supervisor::Launch(DroneId d, std::optional<double> join_t) {
  Incarnation inc;
  inc.drone = d;
  inc.index = Incarnations(d);
  inc.dir = fs::absolute(o_.out_dir) / "nodes" / fmt::format("{}.{}", d, inc.index);
  fs::remove_all(inc.dir);
  fs::create_directories(inc.dir);
  const std::vector<std::string> args = NodeArgs(d, inc.dir, join_t);
  // Everything the child needs is built before fork: it only redirects,
  // enters its namespace and execs.
  std::vector<char*> argv, envp;
  for (const auto& s : args) argv.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  for (const auto& s : env_) envp.push_back(const_cast<char*>(s.c_str()));
  envp.push_back(nullptr);
  const std::string log_path = (inc.dir / "node.log").string();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    if (net_ && !net_->Enter(d)) _exit(126);
    execve(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  inc.pid = pid;
  inc.running = true;
  nodes_.push_back(inc);
  Event(join_t ? fmt::format("replacement started, silent until {:.2f} s", *join_t) : "started", d,
        inc.index);
}

void Supervisor::Kill(DroneId d) {
  for (auto& n : nodes_) {
    if (n.drone == d && n.running) {
      ::kill(n.pid, SIGKILL);
      n.killed = true;
      Event("killed", d, n.index);
    }
  }
}

void Supervisor::Reap() {
  for (auto& n : nodes_) {
    if (!n.running) continue;
    int status = 0;
    if (waitpid(n.pid, &status, WNOHANG) != n.pid) continue;
    n.running = false;
    n.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (!n.killed && n.exit_code != 0)
      Event(fmt::format("failed (exit {})", n.exit_code), n.drone, n.index);
  }
}

bool Supervisor::WaitUntilReady(const std::atomic<bool>& stop) {
  const double give_up = transport::WallNow() + 300.0;
  while (!stop && transport::WallNow() < give_up) {
    Reap();
    bool all = true;
    for (const auto& n : nodes_) {
      if (!n.running) {
        fmt::print(stderr, "error: drone {} exited ({}) while starting; see {}\n", n.drone,
                   n.exit_code, (n.dir / "node.log").string());
        return false;
      }
      all &= fs::exists(n.dir / "ready");
    }
    if (all) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

int Supervisor::Run(const std::atomic<bool>& stop) {
  wall0_ = std::chrono::steady_clock::now();
  double loss = config_.use_comm_model ? config_.comm.link.loss_rate : 0.0;
  if (o_.netns) {
    const std::string why = transport::NetnsSwarm::Unavailable();
    if (!why.empty()) throw ConfigError("--netns: " + why);
    net_ = std::make_unique<transport::NetnsSwarm>(fmt::format("sf{}", getpid()), log_.meta.drones,
                                                   loss);
  }
  start_file_ = fs::absolute(o_.out_dir) / "nodes" / "start_at";
  fs::create_directories(start_file_.parent_path());
  fs::remove(start_file_);
  for (DroneId d : log_.meta.drones) Launch(d);
  if (!WaitUntilReady(stop)) return Finish(true, !stop);
  // Every node has read its log and joined the bus: the log starts
  // startup_s later (discovery settles meanwhile), for all of them.
  clock_ = std::make_unique<transport::LogClock>(transport::WallNow() + o_.startup_s, t0_, o_.rate);
  {
    const fs::path tmp = start_file_.string() + ".tmp";
    std::ofstream(tmp) << fmt::format("{:.6f}\n", clock_->WallAt(t0_));
    fs::rename(tmp, start_file_);
  }
  for (const auto& e : early_) Event(e.what, e.drone, e.incarnation, e.wall);
  early_.clear();
  struct Pending {
    double t;
    DroneId drone;
    bool restart;
  };
  std::vector<Pending> plan;
  for (const auto& k : o_.kills) plan.push_back({k.t, k.drone, false});
  ProgressBar bar("swarm", !o_.quiet);
  const double deadline = clock_->WallAt(t1_) + 30.0 + 5.0 / o_.rate;
  bool timed_out = false;
  while (!stop) {
    Reap();
    const double now = LogNow();
    for (auto it = plan.begin(); it != plan.end();) {
      if (now < it->t) {
        ++it;
        continue;
      }
      const Pending p = *it;
      it = plan.erase(it);
      if (p.restart) {
        // At the planned time: that is when the replacement joins.
        Event("restarted", p.drone, Incarnations(p.drone) - 1, clock_->WallAt(t0_ + p.t));
      } else {
        Kill(p.drone);
        // The replacement reads its log during the outage, so the restart
        // is when it speaks, not when its process starts.
        const double back = p.t + o_.restart_after_s.value_or(0.0);
        if (o_.restart_after_s && t0_ + back <= t1_) {
          Launch(p.drone, back);
          plan.push_back({back, p.drone, true});
        }
        it = plan.begin();
      }
    }
    const bool any = std::any_of(nodes_.begin(), nodes_.end(), [](auto& n) { return n.running; });
    if (!any) break;  // replacements run (silent) from their drone's kill on
    if (transport::WallNow() > deadline) {
      timed_out = true;
      break;
    }
    bar.Update(std::clamp(now / std::max(1e-9, t1_ - t0_), 0.0, 1.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  bar.Finish();
  return Finish(stop, timed_out);
}

int Supervisor::Finish(bool interrupted, bool timed_out) {
  for (auto& n : nodes_) {
    if (n.running) ::kill(n.pid, interrupted ? SIGTERM : SIGKILL);
  }
  for (auto& n : nodes_) {
    if (!n.running) continue;
    int status = 0;
    waitpid(n.pid, &status, 0);
    n.running = false;
    n.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  SwarmSummary summary;
  summary.method = config_.method;
  summary.log_start = t0_;
  summary.prediction_hz = config_.prediction_hz;
  summary.log_duration_s = t1_ - t0_;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  bool ok = !timed_out && !interrupted;
  for (const auto& n : nodes_) {
    summary.nodes.push_back({n.drone, n.index, n.dir, n.killed, n.exit_code});
    if (!n.killed && n.exit_code != 0) ok = false;
  }
  if (net_) {
    for (DroneId d : log_.meta.drones) summary.wire[d] = net_->Counters(d);
    net_->Remove();
  }
  summary.timeline = timeline_;
  summary.settings = {{"rate", o_.rate},
                      {"netns", o_.netns},
                      {"domain", domain_},
                      {"dds_tag", tag_},
                      {"loss", config_.use_comm_model ? config_.comm.link.loss_rate : 0.0},
                      {"latency_ms", config_.comm.link.latency_ms},
                      {"jitter_ms", config_.comm.link.jitter_ms},
                      {"comm_enabled", config_.use_comm_model},
                      {"compute_slowdown", o_.compute_slowdown}};
  MergeSwarmResults(summary, o_.out_dir);
  if (timed_out) fmt::print(stderr, "error: nodes still running 30 s after the log's end\n");
  for (const auto& n : nodes_) {
    if (!n.killed && n.exit_code != 0) {
      fmt::print(stderr, "error: drone {} (process {}) exited {}; see {}\n", n.drone, n.index,
                 n.exit_code, (n.dir / "node.log").string());
    }
  }
  return ok ? 0 : 1;
}

}  // namespace

RunConfig SwarmRunConfig(const SwarmOptions& o) {
  RunConfig config = PresetConfig(o.preset);
  if (!o.config_path.empty()) config = LoadRunConfig(o.config_path, config);
  ApplyLinkFlags(o.link, &config);
  return config;
}

int RunSwarm(const SwarmOptions& o, const std::atomic<bool>& stop) {
  if (!(std::isfinite(o.rate) && o.rate > 0)) throw ConfigError("--rate must be > 0");
  if (o.restart_after_s && !(*o.restart_after_s > 0)) {
    throw ConfigError("--restart-after must be > 0");
  }
  const RunConfig config = SwarmRunConfig(o);
  const SwarmLog log = io::ReadLog(o.log_dir);
  Supervisor sup(o, log, config);
  return sup.Run(stop);
}

}  // namespace swarmfuse::apps
