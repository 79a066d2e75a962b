#include "io/rosbag/rosbag_importer.h"

#include <fmt/format.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "io/detection_frame.h"
#include "io/importers/import_util.h"
#include "io/importers/truth_check.h"
#include "io/log_error.h"
#include "io/rosbag/bag_config.h"
#include "io/rosbag/dynamic_message.h"

namespace swarmfuse::rosbag_io {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& where, const std::string& message) {
  throw io::LogError({where, 0, "", message});
}

// Where a role's value comes from, once the message type is known.
struct Source {
  enum class Kind { kConstant, kField, kBagTime } kind = Kind::kConstant;
  double constant = 0.0;
  MessageSchema::LeafRef ref;
  bool per_element = false;  // a "a[].b" path: one row per element
};

// A topic entry bound to the message type of one connection.
class Binding {
 public:
  Binding(const TopicEntry& entry, const std::string& type, const std::string& definition)
      : entry_(entry), schema_(ParseSchema(entry, type, definition)) {
    const auto defaults = DefaultPaths(entry.stream, type);
    for (const RoleInfo& role : RolesOf(entry.stream)) Bind(role, defaults);
  }

  const TopicEntry& entry() const { return entry_; }
  bool Has(const std::string& role) const { return sources_.count(role) > 0; }

  // Rows in this message: the common length of the per-element fields.
  size_t Rows(const DecodedMessage& m) const {
    std::optional<size_t> n;
    for (const auto& [role, s] : sources_) {
      if (!s.per_element) continue;
      const size_t c = m.Count(s.ref);
      if (n && *n != c) throw MessageError("the '[]' fields have different lengths");
      n = c;
    }
    return n.value_or(1);
  }

  double Get(const std::string& role, const DecodedMessage& m, size_t row, double bag_t) const {
    const Source& s = sources_.at(role);
    switch (s.kind) {
      case Source::Kind::kConstant:
        return s.constant;
      case Source::Kind::kBagTime:
        return bag_t;
      case Source::Kind::kField:
        return s.per_element ? m.NumberAt(s.ref, row) : m.Number(s.ref);
    }
    return 0.0;
  }
  double GetOr(const std::string& role, const DecodedMessage& m, size_t row, double bag_t,
               double fallback) const {
    return Has(role) ? Get(role, m, row, bag_t) : fallback;
  }

  DecodedMessage Decode(const std::vector<uint8_t>& bytes) const {
    return schema_.Decode(bytes.data(), bytes.size());
  }

 private:
  static MessageSchema ParseSchema(const TopicEntry& e, const std::string& type,
                                   const std::string& definition) {
    try {
      return MessageSchema::Parse(type, definition);
    } catch (const MessageError& err) {
      Fail(e.where, fmt::format("topic {}: {}", e.topic, err.what()));
    }
  }

  void Bind(const RoleInfo& role, const std::map<std::string, std::string>& defaults) {
    std::string path;
    if (auto it = entry_.roles.find(role.name); it != entry_.roles.end()) {
      if (it->second.constant) {
        sources_[role.name] = {Source::Kind::kConstant, *it->second.constant, {}, false};
        return;
      }
      path = it->second.path;
    } else if (auto d = defaults.find(role.name); d != defaults.end()) {
      path = d->second;
    } else if (std::string(role.name) == "stamp" && schema_.HasLeaf("header.stamp")) {
      path = "header.stamp";
    }
    if (path.empty()) {
      if (!role.required) return;
      std::string fields;
      for (const auto& p : schema_.LeafPaths()) fields += (fields.empty() ? "" : ", ") + p;
      Fail(entry_.where,
           fmt::format("topic {} ({}): nothing gives '{}': add `{}: <number or field path>`{} "
                       "(fields of {}: {})",
                       entry_.topic, schema_.type(), role.name, role.name,
                       std::string(role.name) == "stamp" ? " or `stamp: bag`" : "", schema_.type(),
                       fields));
    }
    if (std::string(role.name) == "stamp" && path == "bag") {
      sources_[role.name] = {Source::Kind::kBagTime, 0.0, {}, false};
      return;
    }
    try {
      Source s{Source::Kind::kField, 0.0, schema_.NumericLeaf(path), false};
      s.per_element = path.find("[]") != std::string::npos;
      sources_[role.name] = s;
    } catch (const MessageError& err) {
      Fail(entry_.where, fmt::format("topic {}, '{}': {}", entry_.topic, role.name, err.what()));
    }
  }

  const TopicEntry& entry_;
  MessageSchema schema_;
  std::map<std::string, Source> sources_;
};

std::optional<DroneId> IdOf(double v, bool anonymous_ok) {
  if (!std::isfinite(v) || v != std::floor(v) || v > 1e9) return std::nullopt;
  if (v == kAnonymousDrone && anonymous_ok) return kAnonymousDrone;
  if (v < 0) return std::nullopt;
  return static_cast<DroneId>(v);
}

std::optional<Eigen::Quaterniond> UnitQuaternion(double x, double y, double z, double w) {
  Eigen::Quaterniond q(w, x, y, z);
  if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 1e-3) return std::nullopt;
  return q.normalized();
}

// The rows of every stream, with what was dropped and why.
class Collector {
 public:
  Collector()
      : stats_{importers::StreamStats("vio"), importers::StreamStats("groundtruth"),
               importers::StreamStats("uwb ranges"), importers::StreamStats("detections")} {}

  void Add(const Binding& b, const DecodedMessage& m, double bag_t) {
    const size_t rows = b.Rows(m);
    for (size_t i = 0; i < rows; ++i) {
      ++Stats(b).read;
      switch (b.entry().stream) {
        case Stream::kVio:
          AddVio(b, m, i, bag_t);
          break;
        case Stream::kGroundTruth:
          AddTruth(b, m, i, bag_t);
          break;
        case Stream::kRange:
          AddRange(b, m, i, bag_t);
          break;
        case Stream::kDetection:
          AddDetection(b, m, i, bag_t);
          break;
      }
    }
  }
  void DropMessage(const TopicEntry& e, const std::string& why) { Drop(e, why); }

  SwarmLog log;
  std::set<DroneId> vio_drones;
  std::set<DroneId> velocity_missing;
  importers::StreamStats stats_[4];

  importers::StreamStats& Stats(const Binding& b) {
    return stats_[static_cast<int>(b.entry().stream)];
  }

 private:
  void Drop(const TopicEntry& e, const std::string& why) {
    ++stats_[static_cast<int>(e.stream)].dropped[e.topic + ": " + why];
  }

  void AddVio(const Binding& b, const DecodedMessage& m, size_t i, double bt) {
    auto g = [&](const char* r) { return b.Get(r, m, i, bt); };
    const auto drone = IdOf(g("drone"), false);
    const auto q = UnitQuaternion(g("qx"), g("qy"), g("qz"), g("qw"));
    if (!drone) return Drop(b.entry(), "drone is not an id ≥ 0");
    if (!q) return Drop(b.entry(), "orientation is not a unit quaternion");
    VioSample s;
    s.t = g("stamp");
    s.drone = *drone;
    s.p = {g("x"), g("y"), g("z")};
    s.q = *q;
    if (b.Has("vx") && b.Has("vy") && b.Has("vz")) {
      const Eigen::Vector3d v(g("vx"), g("vy"), g("vz"));
      s.v = b.entry().twist_in_child ? Eigen::Vector3d(*q * v) : v;
    } else {
      velocity_missing.insert(*drone);
    }
    if (!std::isfinite(s.t) || !s.p.allFinite() || !s.v.allFinite()) {
      return Drop(b.entry(), "non-finite stamp, position or velocity");
    }
    vio_drones.insert(*drone);
    log.vio.push_back(s);
  }

  void AddTruth(const Binding& b, const DecodedMessage& m, size_t i, double bt) {
    auto g = [&](const char* r) { return b.Get(r, m, i, bt); };
    const auto drone = IdOf(g("drone"), false);
    const auto q = UnitQuaternion(g("qx"), g("qy"), g("qz"), g("qw"));
    if (!drone) return Drop(b.entry(), "drone is not an id ≥ 0");
    if (!q) return Drop(b.entry(), "orientation is not a unit quaternion");
    GroundTruthSample s{g("stamp"), *drone, {g("x"), g("y"), g("z")}, *q};
    if (!std::isfinite(s.t) || !s.p.allFinite())
      return Drop(b.entry(), "non-finite stamp or position");
    log.groundtruth.push_back(s);
  }

  void AddRange(const Binding& b, const DecodedMessage& m, size_t i, double bt) {
    auto g = [&](const char* r) { return b.Get(r, m, i, bt); };
    const auto from = IdOf(g("from"), false), to = IdOf(g("to"), false);
    if (!from || !to || *from == *to) return Drop(b.entry(), "from/to are not two drone ids");
    UwbRange r;
    r.t = g("stamp");
    r.from = *from;
    r.to = *to;
    r.range_m = g("range");
    const double lo = b.GetOr("min_range", m, i, bt, 0.0);
    const double hi = b.GetOr("max_range", m, i, bt, INFINITY);
    // sensor_msgs/Range: a value outside [min_range, max_range] is not a range.
    if (!std::isfinite(r.range_m) || r.range_m < 0 || r.range_m < lo || r.range_m > hi) {
      return Drop(b.entry(), "range not finite or outside [min_range, max_range]");
    }
    const double std_m = b.GetOr("std", m, i, bt, kUnknown);
    r.std_m = std_m > 0 ? std_m : kUnknown;  // 0 or less: unknown
    r.from_antenna = static_cast<int>(b.GetOr("from_antenna", m, i, bt, 0));
    r.to_antenna = static_cast<int>(b.GetOr("to_antenna", m, i, bt, 0));
    if (!std::isfinite(r.t)) return Drop(b.entry(), "non-finite stamp");
    log.uwb.push_back(r);
  }

  void AddDetection(const Binding& b, const DecodedMessage& m, size_t i, double bt) {
    auto g = [&](const char* r) { return b.Get(r, m, i, bt); };
    const auto observer = IdOf(g("observer"), false), target = IdOf(g("target"), true);
    if (!observer || !target || *observer == *target) {
      return Drop(b.entry(), "observer/target are not drone ids (target may be -1)");
    }
    Detection d;
    d.t = g("stamp");
    d.observer = *observer;
    d.target = *target;
    d.p = {g("x"), g("y"), g("z")};
    const double sd = g("sigma_depth_m"), sb = g("sigma_bearing_rad");
    if (!std::isfinite(d.t) || !d.p.allFinite() || d.p.norm() == 0 || !(sd > 0) || !(sb > 0)) {
      return Drop(b.entry(), "non-finite stamp or position, zero position, or sigma ≤ 0");
    }
    d.cov = io::LineOfSightCovariance(d.p, sd, sb);
    log.detections.push_back(d);
  }
};

void ReadBag(const BagConfig& cfg, const fs::path& path, const importers::ProgressFn& progress,
             Collector& c) {
  rosbag::Bag bag;
  try {
    bag.open(path.string(), rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    Fail(path.string(), fmt::format("cannot open the bag: {}", e.what()));
  }
  std::map<std::string, std::vector<const TopicEntry*>> by_topic;
  for (const TopicEntry& t : cfg.topics) by_topic[t.topic].push_back(&t);
  std::set<std::string> present;
  for (const auto* ci : rosbag::View(bag).getConnections()) present.insert(ci->topic);
  for (const TopicEntry& t : cfg.topics) {
    if (present.count(t.topic)) continue;
    std::string list;
    for (const auto& p : present) list += (list.empty() ? "" : ", ") + p;
    Fail(t.where, fmt::format("topic {} is not in {} (its topics: {})", t.topic, path.string(),
                              list.empty() ? "none" : list));
  }
  std::vector<std::string> topics;
  for (const auto& [t, entries] : by_topic) topics.push_back(t);
  rosbag::View view(bag, rosbag::TopicQuery(topics));
  const double total = std::max<double>(1, view.size());
  std::map<std::string, std::vector<Binding>> bindings;  // by topic and type (MD5)
  std::vector<uint8_t> buffer;
  size_t done = 0;
  for (const rosbag::MessageInstance& m : view) {
    auto it = bindings.find(m.getTopic() + "\n" + m.getMD5Sum());
    if (it == bindings.end()) {
      it = bindings.emplace(m.getTopic() + "\n" + m.getMD5Sum(), std::vector<Binding>()).first;
      for (const TopicEntry* e : by_topic[m.getTopic()]) {
        it->second.emplace_back(*e, m.getDataType(), m.getMessageDefinition());
      }
    }
    buffer.resize(m.size());
    ros::serialization::OStream stream(buffer.data(), buffer.size());
    m.write(stream);
    for (const Binding& b : it->second) {
      try {
        c.Add(b, b.Decode(buffer), m.getTime().toSec());
      } catch (const MessageError& e) {
        c.DropMessage(b.entry(), e.what());
      }
    }
    if (progress && ++done % 4096 == 0)
      progress(done / total, "reading " + path.filename().string());
  }
}

template <typename Row, typename Pred>
void DropIf(std::vector<Row>& rows, Pred pred, importers::StreamStats& stats,
            const std::string& why) {
  const size_t before = rows.size();
  rows.erase(std::remove_if(rows.begin(), rows.end(), pred), rows.end());
  if (rows.size() != before) stats.dropped[why] += before - rows.size();
}

// Central differences of position, for VIO without a velocity field.
void DifferentiateVelocity(std::vector<VioSample>& vio, const std::set<DroneId>& drones) {
  std::map<DroneId, std::vector<VioSample*>> by;
  for (VioSample& s : vio) {
    if (drones.count(s.drone)) by[s.drone].push_back(&s);
  }
  for (auto& [d, v] : by) {
    for (size_t k = 0; k < v.size(); ++k) {
      const VioSample* a = v[k > 0 ? k - 1 : k];
      const VioSample* b = v[k + 1 < v.size() ? k + 1 : k];
      v[k]->v =
          b->t > a->t ? Eigen::Vector3d((b->p - a->p) / (b->t - a->t)) : Eigen::Vector3d::Zero();
    }
  }
}

// Drops what names a drone without VIO, converts camera-frame detections.
void Restrict(SwarmLog& log, importers::StreamStats* stats) {
  const std::set<DroneId> ids(log.meta.drones.begin(), log.meta.drones.end());
  const std::string why = "a drone without VIO or not in meta.drones";
  auto out = [&](DroneId d) { return !ids.count(d); };
  DropIf(
      log.vio, [&](const VioSample& s) { return out(s.drone); }, stats[0], why);
  DropIf(
      log.groundtruth, [&](const GroundTruthSample& s) { return out(s.drone); }, stats[1], why);
  DropIf(
      log.uwb, [&](const UwbRange& r) { return out(r.from) || out(r.to); }, stats[2], why);
  DropIf(
      log.detections,
      [&](const Detection& d) {
        return out(d.observer) || (d.target != kAnonymousDrone && out(d.target));
      },
      stats[3], why);
  if (log.meta.detection_frame != DetectionFrame::kCamera) return;
  if (!log.meta.camera) throw std::invalid_argument("meta: detection_frame camera needs camera");
  const io::AttitudeTrack track(log.vio);
  std::vector<Detection> kept;
  for (Detection d : log.detections) {
    const auto q = track.At(d.observer, d.t);
    if (!q) {
      ++stats[3].dropped["camera frame, outside the observer's VIO time span"];
      continue;
    }
    io::CameraToYawAligned(*log.meta.camera, *q, d.p, d.cov);
    kept.push_back(d);
  }
  log.detections = std::move(kept);
}

template <typename Row>
void Shift(std::vector<Row>& rows, Time dt) {
  for (Row& r : rows) r.t -= dt;
}

void AddTruthNotes(const SwarmLog& log, importers::ImportReport& report) {
  if (log.groundtruth.empty()) return;
  const importers::TruthTrack truth(log.groundtruth, 0.2);
  const auto range = importers::UwbRangeErrors(log, truth);
  if (!range.empty()) {
    report.notes.push_back("range − true antenna distance: " +
                           importers::FormatErrorStats(importers::ComputeErrorStats(range)));
  }
  const auto det = importers::ComputeDetectionErrors(log, truth);
  if (!det.position_m.empty()) {
    report.notes.push_back(
        "detection − true relative position, |.|: " +
        importers::FormatErrorStats(importers::ComputeErrorStats(det.position_m)));
  }
}

importers::ImportResult Assemble(const BagConfig& cfg, const RosbagImportOptions& o, Collector& c) {
  importers::ImportResult result;
  SwarmLog& log = result.log;
  log = std::move(c.log);
  if (log.vio.empty()) Fail(o.config.string(), "no VIO message was imported (see the drops)");
  if (cfg.meta) log.meta = *cfg.meta;
  if (!cfg.meta) log.meta.drones.assign(c.vio_drones.begin(), c.vio_drones.end());
  log.meta.provenance = Provenance{};  // a meta file's own provenance is not the bag's
  log.meta.provenance.kind = "imported";
  log.meta.provenance.dataset = "rosbag";
  log.meta.provenance.sequence = o.bag.filename().string();
  importers::ImportReport& report = result.report;
  report.dataset = "ROS bag";
  report.sequence = o.bag.string();
  if (!cfg.keep_stamps) {
    const Time t0 = importers::EarliestTime(log);
    Shift(log.vio, t0), Shift(log.groundtruth, t0), Shift(log.uwb, t0), Shift(log.detections, t0);
    report.notes.push_back(fmt::format("t = bag stamp − {:.9f} s (keep_stamps: false)", t0));
    log.meta.provenance.notes = fmt::format("time origin: bag stamp {:.9f} s", t0);
  }
  if (o.max_duration_s > 0)
    importers::CropLog(log, importers::EarliestTime(log) + o.max_duration_s);
  Restrict(log, c.stats_);
  importers::CleanVio(log.vio, c.stats_[0]);
  importers::CleanGroundTruth(log.groundtruth, c.stats_[1]);
  importers::CleanUwb(log.uwb, c.stats_[2]);
  importers::CleanDetections(log.detections, c.stats_[3]);
  DifferentiateVelocity(log.vio, c.velocity_missing);
  for (DroneId d : c.velocity_missing) {
    report.notes.push_back(
        fmt::format("drone {}: no velocity field, VIO velocity from central "
                    "differences of position",
                    d));
  }
  for (const TopicEntry& t : cfg.topics) {
    if (t.stream == Stream::kVio && t.roles.count("drone") && t.roles.at("drone").constant) {
      report.drone_names[static_cast<DroneId>(*t.roles.at("drone").constant)] = t.topic;
    }
  }
  for (auto& s : c.stats_) report.streams.push_back(s);
  AddTruthNotes(log, report);
  return result;
}

}  // namespace

importers::ImportResult ImportRosbag(const RosbagImportOptions& options) {
  const BagConfig cfg = ReadBagConfig(options.config);
  Collector c;
  ReadBag(cfg, options.bag, options.progress, c);
  return Assemble(cfg, options, c);
}

}  // namespace swarmfuse::rosbag_io
