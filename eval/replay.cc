#include "eval/replay.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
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
// Whether m is an anonymous detection: with labelled_broadcast its
// observer sends it only once labelled (TakeOutgoingDetections).
bool AnonymousDetection(const BroadcastMessage& m) {
  const auto* d = std::get_if<Detection>(&m.payload);
  return d && d->target == kAnonymousDrone;
}

// The arrivals of a message from `from` sent at t to `to`: none (lost), one,
// or two (duplicated).
std::vector<Time> Arrivals(DroneId from, DroneId to, Time t, const ReplayOptions& options,
                           ReplayResult& result) {
  ++result.messages_sent;
  const std::optional<Time> at = options.link ? options.link(from, to, t) : std::optional<Time>(t);
  if (!at) {
    ++result.messages_lost;
    return {};
  }
  std::vector<Time> out = {std::max(*at, t)};
  if (!options.duplicate_link) return out;
  if (const std::optional<Time> again = options.duplicate_link(from, to, *at)) {
    ++result.messages_duplicated;
    out.push_back(std::max(*again, t));
  }
  return out;
}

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
      // Sent labelled by the sender's estimator, if it runs (else raw).
      if (options.labelled_broadcast && AnonymousDetection(msgs[i]) &&
          std::count(observers.begin(), observers.end(), Sender(msgs[i]))) {
        continue;
      }
      for (Time at : Arrivals(Sender(msgs[i]), to, msgs[i].t, options, result)) {
        inbox[o].push_back({at, i});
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

// One estimator in the replay: its inbox, and the labelled broadcasts of the
// others on their way to it (labelled_broadcast), by arrival.
struct Runner {
  std::unique_ptr<RelativeEstimatorInterface> est;
  const std::vector<Delivery>* in = nullptr;
  size_t cursor = 0;
  std::multimap<Time, BroadcastMessage> live;  // equal arrivals keep their order
  std::vector<RelativeEstimate> solves;
};

// Tick t of one estimator: the messages that have arrived, then Advance,
// then (when `predict`) the real-time estimates.
void Step(Runner& r, const std::vector<BroadcastMessage>& msgs, Time t, bool predict,
          ReplayResult& out) {
  while (r.cursor < r.in->size() && (*r.in)[r.cursor].arrival <= t + 1e-9) {
    r.est->OnMessage(msgs[(*r.in)[r.cursor++].index]);
  }
  while (!r.live.empty() && r.live.begin()->first <= t + 1e-9) {
    r.est->OnMessage(r.live.begin()->second);
    r.live.erase(r.live.begin());
  }
  r.solves.clear();
  r.est->Advance(t, &r.solves);
  out.estimates.insert(out.estimates.end(), r.solves.begin(), r.solves.end());
  if (predict) r.est->Predict(t, &out.estimates);
}

// The replay's clock: ticks first .. first + count − 1 of dt.
struct Ticks {
  double dt;
  int64_t first, count;
  int pred_every;  // a prediction every this many ticks
};

// labelled_broadcast: every estimator runs tick k before any runs k + 1, and
// what each labelled in tick k is sent to the others at its time.
void RunLockstep(const std::vector<BroadcastMessage>& msgs, const std::vector<DroneId>& observers,
                 const std::vector<std::vector<Delivery>>& inbox, const EstimatorFactory& make,
                 const ReplayOptions& options, const Ticks& ticks, std::vector<ReplayResult>& per,
                 ReplayResult& result) {
  std::vector<Runner> runners(observers.size());
  size_t o = 0;
  Time t = ticks.first * ticks.dt;
  try {
    for (o = 0; o < observers.size(); ++o) {
      runners[o].est = make(observers[o]);
      runners[o].in = &inbox[o];
    }
    for (int64_t k = 0; k < ticks.count; ++k) {
      t = (ticks.first + k) * ticks.dt;
      for (o = 0; o < observers.size(); ++o) {
        Step(runners[o], msgs, t, k % ticks.pred_every == 0, per[o]);
      }
      for (o = 0; o < observers.size(); ++o) {
        for (Detection& d : runners[o].est->TakeOutgoingDetections()) {
          const BroadcastMessage m{observers[o], t, std::move(d)};
          for (size_t to = 0; to < observers.size(); ++to) {
            if (to == o) continue;  // it has its own raw detection
            for (Time at : Arrivals(observers[o], observers[to], t, options, result)) {
              runners[to].live.emplace(at, m);
            }
          }
        }
      }
      if ((k & 1023) == 0 && options.progress) options.progress(double(k) / ticks.count);
    }
    for (o = 0; o < observers.size(); ++o) TakeOutputs(*runners[o].est, per[o]);
  } catch (const std::exception& e) {
    throw ReplayError(observers[std::min(o, observers.size() - 1)], t, e.what());
  }
}

// Each estimator on its own, up to options.threads at once.
void RunParallel(const std::vector<BroadcastMessage>& msgs, const std::vector<DroneId>& observers,
                 const std::vector<std::vector<Delivery>>& inbox, const EstimatorFactory& make,
                 const ReplayOptions& options, const Ticks& ticks, std::vector<ReplayResult>& per) {
  std::atomic<int64_t> done{0};
  const int64_t total = ticks.count * static_cast<int64_t>(observers.size());
  std::atomic<size_t> next{0};
  std::mutex mu;  // progress callback and the first error
  // An exception escaping an estimator thread would end the process (rc 134,
  // no context): the first one is kept with its drone and time, the other
  // threads stop at their next tick, and Replay throws it as a ReplayError.
  std::atomic<bool> failed{false};
  std::optional<ReplayError> error;

  auto run_one = [&](size_t o) {
    Time t = ticks.first * ticks.dt;
    try {
      Runner r;
      r.est = make(observers[o]);
      r.in = &inbox[o];
      for (int64_t k = 0; k < ticks.count && !failed; ++k) {
        t = (ticks.first + k) * ticks.dt;
        Step(r, msgs, t, k % ticks.pred_every == 0, per[o]);
        if ((k & 1023) == 0 && options.progress) {
          const int64_t d = done.fetch_add(1024) + 1024;
          std::lock_guard<std::mutex> lock(mu);
          options.progress(std::min(1.0, static_cast<double>(d) / total));
        }
      }
      TakeOutputs(*r.est, per[o]);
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
  const Ticks ticks{
      dt, first_tick, std::max<int64_t>(1, last_tick - first_tick + 1),
      std::max(1, static_cast<int>(std::lround(options.tick_hz / options.prediction_hz)))};

  std::vector<ReplayResult> per(observers.size());
  if (options.labelled_broadcast) {
    RunLockstep(msgs, observers, inbox, make, options, ticks, per, result);
  } else {
    RunParallel(msgs, observers, inbox, make, options, ticks, per);
  }
  Append(per, result);
  if (options.progress) options.progress(1.0);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace swarmfuse::eval
