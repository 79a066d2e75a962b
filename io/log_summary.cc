#include "io/log_summary.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <limits>

#include "io/log_format.h"

namespace swarmfuse::io {
namespace {

// Rate of `count` events spread over [t0, t1]: intervals per second.
double Rate(size_t count, Time t0, Time t1) {
  return count >= 2 && t1 > t0 ? static_cast<double>(count - 1) / (t1 - t0) : 0.0;
}

template <typename Row, typename Sender>
StreamSummary Summarize(const char* name, const std::vector<Row>& rows, Sender sender) {
  StreamSummary s;
  s.name = name;
  s.count = rows.size();
  std::map<DroneId, std::pair<Time, Time>> span;
  Time t0 = std::numeric_limits<Time>::infinity(), t1 = -t0;
  for (const Row& r : rows) {
    t0 = std::min(t0, r.t);
    t1 = std::max(t1, r.t);
    const DroneId id = sender(r);
    auto [it, inserted] = span.try_emplace(id, r.t, r.t);
    if (!inserted) {
      it->second.first = std::min(it->second.first, r.t);
      it->second.second = std::max(it->second.second, r.t);
    }
    ++s.count_per_drone[id];
  }
  if (!rows.empty()) {
    s.t_begin = t0;
    s.t_end = t1;
    s.rate_hz = Rate(s.count, t0, t1);
  }
  for (const auto& [id, t] : span) {
    s.rate_hz_per_drone[id] = Rate(s.count_per_drone[id], t.first, t.second);
  }
  return s;
}

}  // namespace

LogSummary SummarizeLog(const SwarmLog& log) {
  LogSummary out;
  out.drones = log.meta.drones;
  out.streams.push_back(Summarize("vio", log.vio, [](const VioSample& s) { return s.drone; }));
  out.streams.push_back(Summarize("uwb", log.uwb, [](const UwbRange& r) { return r.from; }));
  out.streams.push_back(
      Summarize("detections", log.detections, [](const Detection& d) { return d.observer; }));
  if (!log.heights.empty()) {
    out.streams.push_back(
        Summarize("height", log.heights, [](const HeightSample& h) { return h.drone; }));
  }
  out.streams.push_back(Summarize("groundtruth", log.groundtruth,
                                  [](const GroundTruthSample& s) { return s.drone; }));
  bool any = false;
  for (const StreamSummary& s : out.streams) {
    if (s.count == 0) continue;
    out.t_begin = any ? std::min(out.t_begin, s.t_begin) : s.t_begin;
    out.t_end = any ? std::max(out.t_end, s.t_end) : s.t_end;
    any = true;
  }
  out.duration_s = out.t_end - out.t_begin;
  for (const Detection& d : log.detections) out.anonymous_detections += d.target == kAnonymousDrone;

  const Provenance& p = log.meta.provenance;
  if (p.kind == "simulated") {
    out.provenance = fmt::format("simulated: scenario '{}', seed {}, swarmfuse {}", p.scenario,
                                 p.seed, p.software_version.empty() ? "?" : p.software_version);
  } else if (p.kind == "imported") {
    out.provenance = fmt::format("imported: dataset '{}', sequence '{}'", p.dataset, p.sequence);
  } else {
    out.provenance = "unknown";
  }
  out.detection_frame = std::string(DetectionFrameName(log.meta.detection_frame));
  return out;
}

std::string FormatSummary(const LogSummary& s) {
  std::string out;
  auto it = std::back_inserter(out);
  fmt::format_to(it, "drones:     {} ({})\n", s.drones.size(), fmt::join(s.drones, ", "));
  fmt::format_to(it, "time:       {:.3f} .. {:.3f} s (duration {:.3f} s)\n", s.t_begin, s.t_end,
                 s.duration_s);
  fmt::format_to(it, "provenance: {}\n", s.provenance);
  fmt::format_to(it, "detections file frame: {}\n", s.detection_frame);
  fmt::format_to(it, "{:<12} {:>9} {:>10}   per drone (count @ Hz)\n", "stream", "count",
                 "rate Hz");
  for (const StreamSummary& st : s.streams) {
    std::string per;
    for (const auto& [id, n] : st.count_per_drone) {
      if (!per.empty()) per += ", ";
      per += fmt::format("{}: {} @ {:.1f}", id, n, st.rate_hz_per_drone.at(id));
    }
    fmt::format_to(it, "{:<12} {:>9} {:>10.2f}   {}\n", st.name, st.count, st.rate_hz,
                   st.count == 0 ? "-" : per);
  }
  if (s.anonymous_detections > 0) {
    fmt::format_to(it, "unidentified detections (target -1): {}\n", s.anonymous_detections);
  }
  return out;
}

}  // namespace swarmfuse::io
