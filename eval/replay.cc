#include "eval/replay.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace swarmfuse::eval {
namespace {

DroneId Sender(const BroadcastMessage& m) { return m.sender; }

struct Delivery {
  Time arrival;
  size_t index;  // into the broadcast list
};

}  // namespace

std::vector<BroadcastMessage> BroadcastsOf(const SwarmLog& log) {
  std::vector<BroadcastMessage> out;
  out.reserve(log.vio.size() + log.uwb.size() + log.detections.size() + log.heights.size());
  for (const auto& v : log.vio) out.push_back({v.drone, v.t, v});
  // A range is broadcast by the drone that initiated it.
  for (const auto& r : log.uwb) out.push_back({r.from, r.t, r});
  for (const auto& d : log.detections) out.push_back({d.observer, d.t, d});
  for (const auto& h : log.heights) out.push_back({h.drone, h.t, h});
  std::stable_sort(out.begin(), out.end(),
                   [](const BroadcastMessage& a, const BroadcastMessage& b) { return a.t < b.t; });
  return out;
}

namespace {

// Deliveries per observer, decided up front in a fixed order so a seeded
// link model is reproducible whatever the thread schedule.
std::vector<std::vector<Delivery>> Deliveries(const std::vector<BroadcastMessage>& msgs,
                                              const std::vector<DroneId>& observers,
                                              const ReplayOptions& options, ReplayResult& result) {
  std::vector<std::vector<Delivery>> inbox(observers.size());
  for (size_t i = 0; i < msgs.size(); ++i) {
    for (size_t o = 0; o < observers.size(); ++o) {
      const DroneId to = observers[o];
      if (Sender(msgs[i]) == to) {
        inbox[o].push_back({msgs[i].t, i});
        continue;
      }
      ++result.messages_sent;
      std::optional<Time> at = options.link ? options.link(Sender(msgs[i]), to, msgs[i].t)
                                            : std::optional<Time>(msgs[i].t);
      if (!at) {
        ++result.messages_lost;
        continue;
      }
      inbox[o].push_back({std::max(*at, msgs[i].t), i});
      if (!options.duplicate_link) continue;
      if (const std::optional<Time> again = options.duplicate_link(Sender(msgs[i]), to, *at)) {
        ++result.messages_duplicated;
        inbox[o].push_back({std::max(*again, msgs[i].t), i});
      }
    }
  }
  for (auto& in : inbox) {
    std::stable_sort(in.begin(), in.end(),
                     [](const Delivery& a, const Delivery& b) { return a.arrival < b.arrival; });
  }
  return inbox;
}

// The reader refuses such logs (io/log_format.h); an in-memory one would
// step at 100 Hz across centuries, or overflow the tick count.
void CheckSpan(Time t0, Time t1) {
  if (!(std::abs(t0) <= kMaxReplayAbsTimeS && std::abs(t1) <= kMaxReplayAbsTimeS &&
        t1 - t0 <= kMaxReplaySpanS)) {
    throw std::invalid_argument(fmt::format(
        "Replay: the messages span [{}, {}] s; a replay covers at most {:g} s within ±{:g} s", t0,
        t1, kMaxReplaySpanS, kMaxReplayAbsTimeS));
  }
}

// Joins the per-observer results in observer order.
void Append(std::vector<ReplayResult>& per, ReplayResult& result) {
  for (auto& r : per) {
    result.estimates.insert(result.estimates.end(), r.estimates.begin(), r.estimates.end());
    result.init_events.insert(result.init_events.end(), r.init_events.begin(), r.init_events.end());
    result.solves.insert(result.solves.end(), r.solves.begin(), r.solves.end());
    result.health_events.insert(result.health_events.end(), r.health_events.begin(),
                                r.health_events.end());
    result.detection_labels.insert(result.detection_labels.end(), r.detection_labels.begin(),
                                   r.detection_labels.end());
  }
}

// What an estimator keeps until the end of the replay.
void TakeOutputs(RelativeEstimatorInterface& est, ReplayResult& r) {
  r.init_events = est.TakeInitEvents();
  r.solves = est.TakeSolveStats();
  r.health_events = est.TakeHealthEvents();
  r.detection_labels = est.TakeDetectionLabels();
}

}  // namespace

ReplayError::ReplayError(DroneId observer, Time t, const std::string& what)
    : std::runtime_error(
          fmt::format("the estimator of drone {} failed at t = {:.3f} s: {}", observer, t, what)),
      observer_(observer),
      t_(t) {}

ReplayResult Replay(const SwarmLog& log, const EstimatorFactory& make,
                    const ReplayOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  ReplayResult result;
  const std::vector<BroadcastMessage> msgs = BroadcastsOf(log);
  if (msgs.empty()) return result;
  const Time t0 = msgs.front().t, t1 = msgs.back().t;
  result.log_duration_s = t1 - t0;
  CheckSpan(t0, t1);

  std::vector<DroneId> observers = options.observers;
  if (observers.empty()) observers = log.meta.drones;
  const std::vector<std::vector<Delivery>> inbox = Deliveries(msgs, observers, options, result);

  const double dt = 1.0 / options.tick_hz;
  const int64_t first_tick = static_cast<int64_t>(std::ceil(t0 / dt));
  const int64_t last_tick = static_cast<int64_t>(std::floor(t1 / dt));
  const int64_t ticks = std::max<int64_t>(1, last_tick - first_tick + 1);
  const int pred_every =
      std::max(1, static_cast<int>(std::lround(options.tick_hz / options.prediction_hz)));

  std::vector<ReplayResult> per(observers.size());
  std::atomic<int64_t> done{0};
  const int64_t total = ticks * static_cast<int64_t>(observers.size());
  std::atomic<size_t> next{0};
  std::mutex mu;  // progress callback and the first error
  // An exception escaping an estimator thread would end the process (rc 134,
  // no context): the first one is kept with its drone and time, the other
  // threads stop at their next tick, and Replay throws it as a ReplayError.
  std::atomic<bool> failed{false};
  std::optional<ReplayError> error;

  auto run_one = [&](size_t o) {
    Time t = first_tick * dt;
    try {
      std::unique_ptr<RelativeEstimatorInterface> est = make(observers[o]);
      ReplayResult& r = per[o];
      const auto& in = inbox[o];
      size_t cursor = 0;
      std::vector<RelativeEstimate> solves;
      for (int64_t k = 0; k < ticks && !failed; ++k) {
        t = (first_tick + k) * dt;
        while (cursor < in.size() && in[cursor].arrival <= t + 1e-9) {
          est->OnMessage(msgs[in[cursor].index]);
          ++cursor;
        }
        solves.clear();
        est->Advance(t, &solves);
        r.estimates.insert(r.estimates.end(), solves.begin(), solves.end());
        if (k % pred_every == 0) est->Predict(t, &r.estimates);
        if ((k & 1023) == 0 && options.progress) {
          const int64_t d = done.fetch_add(1024) + 1024;
          std::lock_guard<std::mutex> lock(mu);
          options.progress(std::min(1.0, static_cast<double>(d) / total));
        }
      }
      TakeOutputs(*est, r);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error.emplace(observers[o], t, e.what());
      failed = true;
    }
  };

  const int threads = std::max(1, std::min<int>(options.threads, observers.size()));
  std::vector<std::thread> pool;
  for (int w = 0; w < threads; ++w) {
    pool.emplace_back([&]() {
      for (size_t o = next++; o < observers.size() && !failed; o = next++) run_one(o);
    });
  }
  for (auto& th : pool) th.join();
  if (error) throw *error;

  Append(per, result);
  if (options.progress) options.progress(1.0);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace swarmfuse::eval
