#include "apps/node.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "eval/replay.h"
#include "eval/results_io.h"
#include "eval/statistics.h"
#include "io/log_reader.h"
#include "transport/inbox.h"
#include "transport/log_clock.h"
#include "transport/packetizer.h"

namespace swarmfuse::apps {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// In slices of at most 50 ms when `stop` is given, so a signal ends a long wait.
void SleepUntilWall(double wall, const std::atomic<bool>* stop = nullptr) {
  for (double dt; (dt = wall - transport::WallNow()) > 0 && !(stop && *stop);) {
    std::this_thread::sleep_for(std::chrono::duration<double>(stop ? std::min(dt, 0.05) : dt));
  }
}

// What a node measured about itself, for node.json.
struct NodeCounters {
  int64_t ticks = 0, late_ticks = 0;
  double max_lag_ms = 0;  // how far behind schedule a tick started
  uint64_t packets_sent = 0, bytes_sent = 0;
  std::vector<double> advance_ms;  // wall time of each Advance that solved
  Time first_t = 0, last_t = 0;
};

// 0 when the node never solved (JSON has no NaN).
double Percentile(const std::vector<double>& v, double q) {
  return v.empty() ? 0.0 : eval::Quantile(v, q);
}

// The per-node state a run needs, built from the options.
struct NodeSetup {
  SwarmLog log;
  std::vector<BroadcastMessage> own;   // this drone's and the anchors' messages, by stamp
  std::vector<BroadcastMessage> send;  // ... of them, those broadcast as they are
  bool labelled_broadcast = false;     // anonymous detections go out labelled
  Time t0 = 0, t1 = 0;                 // the log's first and last stamp
};

NodeSetup Prepare(const NodeOptions& o) {
  io::ReadOptions ro;
  // Only the baselines' oracle inputs need the ground truth.
  ro.load_groundtruth = o.config.method == "vio_only" || o.config.method == "ekf";
  NodeSetup s;
  s.log = io::ReadLog(o.log_dir, ro);
  const auto& drones = s.log.meta.drones;
  if (std::find(drones.begin(), drones.end(), o.drone) == drones.end()) {
    throw ConfigError(fmt::format("--drone {}: not a drone of {}", o.drone, o.log_dir.string()));
  }
  for (DroneId d : NodeIds(s.log.meta)) {
    if (d > transport::kMaxWireDroneId) {
      throw ConfigError(fmt::format("{}: drone id {} does not fit the broadcast (0..{})",
                                    o.log_dir.string(), d, transport::kMaxWireDroneId));
    }
  }
  CalibrateRangesForMethod(o.config, &s.log);
  const std::vector<BroadcastMessage> all = eval::BroadcastsOf(s.log);
  if (all.empty()) throw ConfigError(o.log_dir.string() + ": the log holds no measurements");
  s.t0 = all.front().t;
  s.t1 = all.back().t;
  // With labelled broadcast, the estimator sends its anonymous detections
  // once it has labelled them (NodeLoop::Tick), not as measured.
  s.labelled_broadcast = LabelledBroadcast(o.config, s.log);
  const auto& anchors = s.log.meta.anchors;
  for (const auto& m : all) {
    // Anchors are infrastructure every node knows: nobody sends their
    // constant VIO and height, each node feeds them to itself.
    if (std::find(anchors.begin(), anchors.end(), m.sender) != anchors.end()) {
      s.own.push_back(m);
      continue;
    }
    if (m.sender != o.drone) continue;
    s.own.push_back(m);
    const auto* d = std::get_if<Detection>(&m.payload);
    if (!(s.labelled_broadcast && d && d->target == kAnonymousDrone)) s.send.push_back(m);
  }
  return s;
}

transport::InboxOptions InboxOptionsFor(const NodeOptions& o) {
  transport::InboxOptions io;
  io.use_comm_model = o.config.use_comm_model;
  io.comm = o.config.comm;
  io.apply_loss = !o.network_loses;
  io.seed = o.config.comm_seed;
  return io;
}

void WriteJson(const std::filesystem::path& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

void WriteSummaries(const NodeOptions& o, const NodeSetup& s, const NodeCounters& c,
                    const transport::LinkStats& link, double wall_s, const std::string& error) {
  uint64_t expected = 0, lost = 0;
  for (const auto& [d, st] : link.senders) {
    expected += st.packets + st.seq_gaps;
    lost += st.seq_gaps + st.stage_lost;
  }
  // run.json as `swarmfuse run` writes it; its message counts are packets
  // this node was sent (received or known lost by their sequence numbers).
  WriteJson(o.out_dir / "run.json", {{"method", o.config.method},
                                     {"wall_s", wall_s},
                                     {"log_duration_s", c.last_t - c.first_t},
                                     {"messages_sent", expected},
                                     {"messages_lost", lost}});
  nlohmann::json j;
  j["drone"] = o.drone;
  j["method"] = o.config.method;
  j["rate"] = o.rate;
  j["compute_slowdown"] = o.compute_slowdown;
  j["log_start_t"] = s.t0;
  j["first_t"] = c.first_t;
  j["last_t"] = c.last_t;
  j["ticks"] = c.ticks;
  j["late_ticks"] = c.late_ticks;
  j["max_lag_ms"] = c.max_lag_ms;
  j["packets_sent"] = c.packets_sent;
  j["bytes_sent"] = c.bytes_sent;
  j["solves"] = c.advance_ms.size();
  j["solve_wall_ms_median"] = Percentile(c.advance_ms, 0.5);
  j["solve_wall_ms_max"] = Percentile(c.advance_ms, 1.0);
  j["receive"] = link.ToJson();
  j["error"] = error;
  WriteJson(o.out_dir / "node.json", j);
}

}  // namespace

void ApplyLinkFlags(const LinkFlags& f, RunConfig* c) {
  if (f.loss) c->comm.link.loss_rate = *f.loss;
  if (f.latency_ms) c->comm.link.latency_ms = *f.latency_ms;
  if (f.jitter_ms) c->comm.link.jitter_ms = *f.jitter_ms;
  if (f.loss || f.latency_ms || f.jitter_ms) c->use_comm_model = true;
}

void ValidateNodeOptions(const NodeOptions& o) {
  auto positive = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0)) throw ConfigError(fmt::format("{} must be > 0", name));
  };
  positive(o.rate, "--rate");
  positive(o.tick_hz, "tick rate");
  positive(o.config.prediction_hz, "prediction_hz");
  if (!(std::isfinite(o.compute_slowdown) && o.compute_slowdown >= 1.0)) {
    throw ConfigError("--compute-slowdown must be ≥ 1");
  }
  if (o.config.estimator.compute_slowdown != 0) {
    throw ConfigError(
        "estimator.compute_slowdown models compute latency in offline replay; a node's latency "
        "is real (use --compute-slowdown for a slower board)");
  }
  if (o.duration_s) positive(*o.duration_s, "--duration");
  if (o.join_at_s && !(std::isfinite(*o.join_at_s) && *o.join_at_s >= 0)) {
    throw ConfigError("--join-at must be ≥ 0");
  }
  if (o.start_wall && !std::isfinite(*o.start_wall)) throw ConfigError("--start-at: not finite");
}

namespace {

// The tick loop of RunNode (see node.h for its order).
class NodeLoop {
 public:
  NodeLoop(const NodeOptions& o, NodeSetup& s, const transport::LogClock& clock,
           transport::Inbox& inbox, transport::DdsBus& bus)
      : o_(o),
        s_(s),
        inbox_(inbox),
        bus_(bus),
        clock_(clock),
        packetizer_(o.drone, s.send),
        writer_(o.out_dir, o.drone, o.config.estimator.output_covariance) {}

  const NodeCounters& counters() const { return c_; }

  void Run(RelativeEstimatorInterface& est, const std::atomic<bool>& stop) {
    const double dt = 1.0 / o_.tick_hz;
    const int64_t first = static_cast<int64_t>(std::ceil(s_.t0 / dt - 1e-9));
    Time end = s_.t1;
    if (o_.duration_s) end = std::min(end, s_.t0 + *o_.duration_s);
    const int pred_every =
        std::max(1, static_cast<int>(std::lround(o_.tick_hz / o_.config.prediction_hz)));
    SleepUntilWall(clock_.WallAt(s_.t0), &stop);
    // A node that starts late joins the shared clock where it is now.
    int64_t k = std::max(first, static_cast<int64_t>(std::ceil(clock_.Now() / dt)));
    packetizer_.SkipBefore(k * dt);
    while (own_ < s_.own.size() && s_.own[own_].t < k * dt) ++own_;
    c_.first_t = k * dt;
    auto last_flush = Clock::now();
    while (!stop && k * dt <= end + 1e-9) {
      const Time t = k * dt;
      SleepUntilWall(clock_.WallAt(t));
      c_.max_lag_ms = std::max(c_.max_lag_ms, 1e3 * (transport::WallNow() - clock_.WallAt(t)));
      Tick(est, t, (k - first) % pred_every == 0);
      c_.last_t = t;
      ++c_.ticks;
      if (Since(last_flush) > 0.2) {
        Flush(est);
        last_flush = Clock::now();
      }
      // Ticks that passed during this one are not run: no output for them.
      const int64_t now_k = static_cast<int64_t>(std::floor(clock_.Now() / dt + 1e-9));
      c_.late_ticks += std::max<int64_t>(0, now_k - (k + 1));
      k = std::max(k + 1, now_k);
    }
    Flush(est);
  }

 private:
  void Tick(RelativeEstimatorInterface& est, Time t, bool predict) {
    while (own_ < s_.own.size() && s_.own[own_].t <= t) est.OnMessage(s_.own[own_++]);
    packets_.clear();
    packetizer_.Due(t, &packets_);
    for (const auto& p : packets_) {
      c_.bytes_sent += bus_.Publish(p);
      ++c_.packets_sent;
    }
    for (const auto& m : inbox_.TakeDue(t)) est.OnMessage(m);
    if (predict) est.Predict(t, &estimates_);
    const auto w0 = Clock::now();
    const size_t before = estimates_.size();
    est.Advance(t, &estimates_);
    const double w = Since(w0);
    for (Detection& d : est.TakeOutgoingDetections()) {
      if (s_.labelled_broadcast) packetizer_.Push({o_.drone, t, std::move(d)});
    }
    if (estimates_.size() > before) c_.advance_ms.push_back(1e3 * w);
    if (o_.compute_slowdown > 1.0) {
      std::this_thread::sleep_for(std::chrono::duration<double>((o_.compute_slowdown - 1.0) * w));
    }
  }

  void Flush(RelativeEstimatorInterface& est) {
    writer_.Append(estimates_, est.TakeSolveStats(), est.TakeInitEvents(), est.TakeHealthEvents());
    estimates_.clear();
  }

  const NodeOptions& o_;
  NodeSetup& s_;
  transport::Inbox& inbox_;
  transport::DdsBus& bus_;
  const transport::LogClock& clock_;
  transport::Packetizer packetizer_;
  eval::ResultsAppender writer_;
  size_t own_ = 0;
  std::vector<transport::Packet> packets_;
  std::vector<RelativeEstimate> estimates_;
  NodeCounters c_;
};

// The wall-clock time at which the log starts (see NodeOptions).
double WaitForStart(const NodeOptions& o, const std::atomic<bool>& stop) {
  if (!o.start_file) return o.start_wall.value_or(transport::WallNow());
  std::filesystem::create_directories(o.out_dir);
  std::ofstream(o.out_dir / "ready") << "ready\n";
  const double give_up = transport::WallNow() + 300.0;
  while (transport::WallNow() < give_up) {
    if (stop) return transport::WallNow();  // the loop then ends at once
    std::ifstream in(*o.start_file);
    double wall = 0;
    if (in >> wall && std::isfinite(wall)) return wall;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  throw std::runtime_error(o.start_file->string() + ": no start time after 300 s");
}

}  // namespace

int RunNode(const NodeOptions& o, const std::atomic<bool>& stop) {
  const auto wall0 = Clock::now();
  ValidateNodeOptions(o);
  NodeSetup s = Prepare(o);
  // Real time is real here, so a solve gets a wall-clock limit (replay has none).
  RunConfig config = o.config;
  if (config.estimator.solver.max_time_s == 0) {
    config.estimator.solver.max_time_s = kNodeSolveLimitS;
  }
  std::unique_ptr<RelativeEstimatorInterface> est = MakeEstimatorFactory(s.log, config)(o.drone);
  transport::DecodeContext ctx;
  ctx.drones = NodeIds(s.log.meta);  // a range to an anchor is a peer's too
  ctx.self = o.drone;
  std::optional<transport::LogClock> clock;
  transport::Inbox inbox(ctx, InboxOptionsFor(o));
  // Declared after what its receive thread uses, so it stops first.
  transport::DdsBus bus(o.dds);
  std::optional<NodeLoop> loop;
  std::string error;
  try {
    clock.emplace(WaitForStart(o, stop), s.t0, o.rate);
    loop.emplace(o, s, *clock, inbox, bus);
    SleepUntilWall(clock->WallAt(s.t0 + o.join_at_s.value_or(0.0)), &stop);
    bus.StartReceiving([&](const transport::WireBroadcast& w) { inbox.OnSample(w, clock->Now()); });
    loop->Run(*est, stop);
  } catch (const std::exception& e) {
    error = e.what();
  }
  const NodeCounters counters = loop ? loop->counters() : NodeCounters{};
  transport::LinkStats link = inbox.stats();
  link.rejected[static_cast<int>(transport::Reject::kMalformed)] += bus.MalformedSamples();
  WriteSummaries(o, s, counters, link, Since(wall0), error);
  if (!error.empty()) {
    fmt::print(stderr, "error: drone {}: {}\n", o.drone, error);
    return 1;
  }
  return 0;
}

}  // namespace swarmfuse::apps
