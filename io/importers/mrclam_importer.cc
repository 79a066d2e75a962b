#include "io/importers/mrclam_importer.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <stdexcept>

#include "core/pose4.h"
#include "core/version.h"
#include "io/csv_reader.h"
#include "io/importers/dataset_paths.h"
#include "io/importers/import_util.h"
#include "io/importers/odometry.h"
#include "io/importers/stream_cleaning.h"
#include "io/importers/table_reader.h"
#include "io/importers/truth_check.h"
#include "io/log_format.h"

namespace swarmfuse::importers {
namespace {

namespace fs = std::filesystem;

TableFormat DatFormat(std::vector<std::string> columns) {
  TableFormat f;
  f.whitespace = true;
  f.comment = '#';
  f.columns = std::move(columns);
  return f;
}

std::map<int, int> ReadBarcodes(const fs::path& path) {
  TableReader r(path, DatFormat({"subject", "barcode"}));
  std::map<int, int> subject_of;
  while (r.Next()) {
    const int subject = r.Int(0), barcode = r.Int(1);
    if (!subject_of.emplace(barcode, subject).second) {
      throw r.Error(1, fmt::format("barcode {} listed twice", barcode));
    }
  }
  return subject_of;
}

// Odometry pose error after aligning odometry to the truth at its first
// sample: at the last sample with truth, and the path length in between.
struct OdometryDrift {
  double error_m = 0, path_m = 0, duration_s = 0;
  bool valid = false;
};

OdometryDrift MeasureDrift(const std::vector<VioSample>& vio, DroneId id, const TruthTrack& truth) {
  OdometryDrift d;
  const VioSample* first = nullptr;
  const VioSample* last = nullptr;
  std::optional<TruthTrack::Pose> t0, t1, prev;
  for (const VioSample& s : vio) {
    if (s.drone != id) continue;
    const auto g = truth.At(id, s.t);
    if (!g) continue;
    if (!first) {
      first = &s;
      t0 = g;
    }
    if (prev) d.path_m += (g->p - prev->p).norm();
    prev = g;
    last = &s;
    t1 = g;
  }
  if (!first || last == first) return d;
  const Pose4 world_from_odom =
      Pose4FromPose6(t0->p, t0->q) * Pose4FromPose6(first->p, first->q).Inverse();
  const Pose4 predicted = world_from_odom * Pose4FromPose6(last->p, last->q);
  d.error_m = (predicted.p() - Pose4FromPose6(t1->p, t1->q).p()).norm();
  d.duration_s = last->t - first->t;
  d.valid = true;
  return d;
}

void Progress(const MrclamOptions& o, double fraction, const std::string& stage) {
  if (o.progress) o.progress(fraction, stage);
}

void CheckNoise(const MrclamNoise& noise) {
  if (!(noise.range_sigma_m >= 0 && noise.range_sigma_per_m >= 0 && noise.bearing_sigma_rad > 0 &&
        noise.z_sigma_m > 0 && noise.range_sigma_m + noise.range_sigma_per_m > 0)) {
    throw std::invalid_argument("MRCLAM: noise sigmas must be > 0");
  }
}

// The dataset directory: src itself, or src/sequence when src is the root.
fs::path DatasetDir(const MrclamOptions& o) {
  fs::path dir = WithoutTrailingSlash(o.src);
  if (!fs::is_directory(dir)) throw std::runtime_error("MRCLAM: not a directory: " + dir.string());
  if (!fs::exists(dir / "Barcodes.dat") && fs::is_directory(dir / o.sequence)) dir /= o.sequence;
  return dir;
}

// Robots: every N with a RobotN_Odometry.dat, sorted.
std::vector<DroneId> FindRobots(const fs::path& dir) {
  static const std::regex re("Robot([0-9]+)_Odometry\\.dat");
  std::vector<DroneId> robots;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    int id = 0;
    // A number too large for an id names no robot of the dataset.
    if (std::regex_match(name, m, re) && io::ParseInt(m[1].str(), id)) robots.push_back(id);
  }
  std::sort(robots.begin(), robots.end());
  if (robots.size() < 2) {
    throw std::runtime_error(fmt::format("MRCLAM: {} holds {} RobotN_Odometry.dat files; need 2",
                                         dir.string(), robots.size()));
  }
  return robots;
}

struct RawMeasurement {
  Time t;
  DroneId observer, target;
  double range, bearing;
};

// What the .dat files hold, in their own (Unix) time, before cleaning.
struct MrclamStreams {
  StreamStats gt_stats{"RobotN_Groundtruth.dat"};
  StreamStats odo_stats{"RobotN_Odometry.dat"};
  StreamStats det_stats{"RobotN_Measurement.dat"};
  size_t landmark = 0, unknown = 0, self = 0, bad_range = 0;  // measurements dropped
  std::map<DroneId, std::vector<OdometryRow>> odometry;
  std::map<DroneId, double> max_odo_gap;
  std::vector<RawMeasurement> measurements;
};

void ReadGroundTruth(const fs::path& dir, DroneId id, StreamStats& stats,
                     std::vector<GroundTruthSample>& out) {
  TableReader r(dir / fmt::format("Robot{}_Groundtruth.dat", id),
                DatFormat({"time", "x", "y", "orientation"}));
  std::vector<GroundTruthSample> rows;
  while (r.Next()) {
    GroundTruthSample s;
    s.t = r.Stamp(0);
    s.drone = id;
    s.p =
        Eigen::Vector3d(r.Double(1, io::kMaxAbsPositionM), r.Double(2, io::kMaxAbsPositionM), 0.0);
    s.q = YawQuaternion(r.Double(3));
    rows.push_back(s);
  }
  stats.read += rows.size();
  stats.out_of_order += CountOutOfOrder(
      rows, [](const auto& s) { return s.t; }, [](const auto& s) { return s.drone; });
  out.insert(out.end(), rows.begin(), rows.end());
}

void ReadOdometry(const fs::path& dir, DroneId id, StreamStats& stats,
                  std::vector<OdometryRow>& rows) {
  TableReader r(dir / fmt::format("Robot{}_Odometry.dat", id),
                DatFormat({"time", "forward velocity", "angular velocity"}));
  // Velocities bounded like the log's: a corrupt one would integrate to
  // positions beyond the limits.
  while (r.Next()) {
    rows.push_back({r.Stamp(0), r.Double(1, io::kMaxSpeedMps), r.Double(2, 1e3)});
  }
  stats.read += rows.size();
  stats.out_of_order += CountOutOfOrder(
      rows, [](const auto& s) { return s.t; }, [](const auto&) { return 0; });
}

// Keeps the camera measurements of other robots; landmarks, unknown and own
// barcodes and unusable ranges are counted.
void ReadMeasurements(const fs::path& dir, DroneId id, const std::map<int, int>& subject_of,
                      const std::set<DroneId>& robot_set, MrclamStreams& s) {
  TableReader r(dir / fmt::format("Robot{}_Measurement.dat", id),
                DatFormat({"time", "barcode", "range", "bearing"}));
  std::vector<RawMeasurement> rows;
  while (r.Next()) {
    ++s.det_stats.read;
    const Time t = r.Stamp(0);
    const int barcode = r.Int(1);
    const auto it = subject_of.find(barcode);
    if (it == subject_of.end()) {
      ++s.unknown;
      continue;
    }
    if (!robot_set.count(it->second)) {
      ++s.landmark;
      continue;
    }
    if (it->second == id) {
      ++s.self;
      continue;
    }
    const double range = r.OptionalDouble(2, kUnknown), bearing = r.OptionalDouble(3, kUnknown);
    if (!(range > 0) || std::isnan(bearing)) {
      ++s.bad_range;
      continue;
    }
    rows.push_back({t, id, it->second, range, bearing});
  }
  s.det_stats.out_of_order += CountOutOfOrder(
      rows, [](const auto& m) { return m.t; }, [](const auto&) { return 0; });
  s.measurements.insert(s.measurements.end(), rows.begin(), rows.end());
}

// Reads each robot's three files in turn (the first bad file stops the import).
void ReadStreams(const MrclamOptions& o, const fs::path& dir, const std::vector<DroneId>& robots,
                 const std::map<int, int>& subject_of, MrclamStreams& s, SwarmLog& log) {
  const std::set<DroneId> robot_set(robots.begin(), robots.end());
  for (size_t i = 0; i < robots.size(); ++i) {
    const DroneId id = robots[i];
    Progress(o, 0.7 * i / robots.size(), fmt::format("reading robot {}", id));
    ReadGroundTruth(dir, id, s.gt_stats, log.groundtruth);
    ReadOdometry(dir, id, s.odo_stats, s.odometry[id]);
    ReadMeasurements(dir, id, subject_of, robot_set, s);
  }
}

// One time origin for all files: the whole second before the first stamp.
Time TimeOrigin(const SwarmLog& log, const MrclamStreams& s) {
  Time t0 = std::numeric_limits<Time>::infinity();
  for (const GroundTruthSample& g : log.groundtruth) t0 = std::min(t0, g.t);
  for (const auto& [id, rows] : s.odometry) {
    for (const OdometryRow& r : rows) t0 = std::min(t0, r.t);
  }
  for (const RawMeasurement& m : s.measurements) t0 = std::min(t0, m.t);
  return std::isfinite(t0) ? std::floor(t0) : 0.0;
}

// The files stamp in ms; rounding after the shift keeps them short and exact.
Time Shift(Time t, Time t0) { return std::round((t - t0) * 1e6) / 1e6; }

// Cleans each robot's odometry and integrates it into the log's VIO.
void IntegrateAll(const MrclamOptions& o, Time t0, MrclamStreams& s, SwarmLog& log) {
  for (auto& [id, rows] : s.odometry) {
    for (OdometryRow& r : rows) r.t = Shift(r.t, t0);
    const auto less = [](const OdometryRow& a, const OdometryRow& b) { return a.t < b.t; };
    s.odo_stats.duplicates += SortAndDropDuplicates(
        rows, less, [](const auto& a, const auto& b) { return a.v == b.v && a.omega == b.omega; });
    // Same time, different command: the later row wins (the earlier one would
    // last zero seconds).
    s.odo_stats.conflicts += KeepOnePerClass(rows, less, /*keep_last=*/true);
    for (size_t k = 1; k < rows.size(); ++k) {
      s.max_odo_gap[id] = std::max(s.max_odo_gap[id], rows[k].t - rows[k - 1].t);
    }
    const std::vector<VioSample> vio = Decimate(IntegrateOdometry(id, rows), o.vio_rate_hz);
    log.vio.insert(log.vio.end(), vio.begin(), vio.end());
  }
  s.odo_stats.kept = log.vio.size();
  StreamStats unused;
  CleanVio(log.vio, unused);  // sorts by (t, drone)
}

// Range and bearing → body-frame detections (and UWB ranges when asked).
void BuildDetections(const MrclamOptions& o, Time t0, MrclamStreams& s, SwarmLog& log,
                     StreamStats& uwb_stats) {
  const MrclamNoise& noise = o.noise;
  for (const RawMeasurement& m : s.measurements) {
    Detection d;
    d.t = Shift(m.t, t0);
    d.observer = m.observer;
    d.target = m.target;
    d.p = Eigen::Vector3d(m.range * std::cos(m.bearing), m.range * std::sin(m.bearing), 0.0);
    const double sigma_r = noise.range_sigma_m + noise.range_sigma_per_m * m.range;
    d.cov = RangeBearingCovariance(m.range, m.bearing, sigma_r, noise.bearing_sigma_rad,
                                   noise.z_sigma_m);
    log.detections.push_back(d);
    if (o.range_as_uwb) {
      UwbRange u;
      u.t = d.t;
      u.from = m.observer;
      u.to = m.target;
      u.range_m = m.range;
      u.std_m = sigma_r;
      log.uwb.push_back(u);
    }
  }
  CleanDetections(log.detections, s.det_stats);
  s.det_stats.dropped["landmark (ignored)"] = s.landmark;
  s.det_stats.dropped["unknown barcode"] = s.unknown;
  s.det_stats.dropped["own barcode"] = s.self;
  s.det_stats.dropped["no or non-positive range"] = s.bad_range;
  if (o.range_as_uwb) CleanUwb(log.uwb, uwb_stats);
}

void FillMeta(const MrclamOptions& o, const std::vector<DroneId>& robots, Time t0,
              const std::string& sequence, LogMeta& meta) {
  const MrclamNoise& noise = o.noise;
  meta.drones = robots;
  meta.detection_frame = DetectionFrame::kYawAlignedBody;
  if (o.range_as_uwb) meta.noise.uwb_std_m = kUnknown;  // per row
  Provenance& p = meta.provenance;
  p.kind = "imported";
  p.dataset = "UTIAS MRCLAM";
  p.sequence = sequence;
  p.software_version = kVersion;
  p.notes = fmt::format(
      "Robots 1-{} (subject numbers). t = Unix time - {:.0f} s. VIO: wheel odometry integrated as "
      "unicycle arcs, identity at each robot's first row. Detections: camera range r and bearing "
      "b to other robots' barcodes as (r cos b, r sin b, 0) in the observer's body frame, sigma_r "
      "= {} + {} r m, sigma_b = {} rad, sigma_z = {} m; landmarks ignored.{}",
      robots.back(), t0, noise.range_sigma_m, noise.range_sigma_per_m, noise.bearing_sigma_rad,
      noise.z_sigma_m, o.range_as_uwb ? " Camera ranges also written as UWB ranges." : "");
}

void FillReportStreams(const MrclamOptions& o, const std::vector<DroneId>& robots,
                       const SwarmLog& log, MrclamStreams& s, StreamStats& uwb_stats,
                       ImportReport& report) {
  for (DroneId id : robots) report.drone_names[id] = fmt::format("Robot{}", id);
  s.gt_stats.kept = log.groundtruth.size();
  s.odo_stats.kept = log.vio.size();
  s.det_stats.kept = log.detections.size();
  report.streams = {s.gt_stats, s.odo_stats, s.det_stats};
  if (o.range_as_uwb) {
    uwb_stats.read = log.uwb.size() + uwb_stats.duplicates;
    uwb_stats.kept = log.uwb.size();
    report.streams.push_back(uwb_stats);
  }
}

// Robust σ of the range error by true range, to compare with σ_r(r).
std::string RangeSigmaByTrueRange(const DetectionErrors& e, const MrclamNoise& noise) {
  const double edges[] = {0, 1.5, 3, 5, 1e9};
  std::string bins;
  for (int b = 0; b < 4; ++b) {
    std::vector<double> sel;
    double mean_r = 0;
    for (size_t i = 0; i < e.range_m.size(); ++i) {
      if (e.true_range_m[i] >= edges[b] && e.true_range_m[i] < edges[b + 1]) {
        sel.push_back(e.range_m[i]);
        mean_r += e.true_range_m[i];
      }
    }
    if (sel.empty()) continue;
    mean_r /= sel.size();
    bins += fmt::format("{}r≈{:.1f} m: {:.3f} (model {:.3f}, n {})", bins.empty() ? "" : "; ",
                        mean_r, ComputeErrorStats(sel).robust_sigma,
                        noise.range_sigma_m + noise.range_sigma_per_m * mean_r, sel.size());
  }
  return bins;
}

void AddDetectionNotes(const MrclamNoise& noise, const SwarmLog& log, const TruthTrack& truth,
                       ImportReport& report) {
  const DetectionErrors e = ComputeDetectionErrors(log, truth);
  report.notes.push_back(
      fmt::format("detections with truth: {} of {}", e.position_m.size(), log.detections.size()));
  report.notes.push_back("detection position error vs truth [m]: " +
                         FormatErrorStats(ComputeErrorStats(e.position_m)));
  report.notes.push_back("detection range error [m]: " +
                         FormatErrorStats(ComputeErrorStats(e.range_m)));
  report.notes.push_back("detection bearing error [rad]: " +
                         FormatErrorStats(ComputeErrorStats(e.bearing_rad), 4));
  report.notes.push_back("detection range robust σ by true range: " +
                         RangeSigmaByTrueRange(e, noise));
}

void AddOdometryNotes(const std::vector<DroneId>& robots, const SwarmLog& log,
                      const TruthTrack& truth, std::map<DroneId, double>& max_odo_gap,
                      ImportReport& report) {
  std::string drift, gaps;
  for (DroneId id : robots) {
    const OdometryDrift d = MeasureDrift(log.vio, id, truth);
    if (d.valid) {
      drift += fmt::format("{}{}: {:.2f} m after {:.0f} m / {:.0f} s", drift.empty() ? "" : "; ",
                           id, d.error_m, d.path_m, d.duration_s);
    }
    gaps += fmt::format("{}{}: {:.2f} s", gaps.empty() ? "" : ", ", id, max_odo_gap[id]);
  }
  report.notes.push_back("odometry drift (aligned to truth at the first sample): " + drift);
  report.notes.push_back("longest odometry gap per robot: " + gaps);
}

// Time span and longest gap of each robot's ground truth.
std::string GroundTruthSpans(const std::vector<GroundTruthSample>& groundtruth) {
  std::map<DroneId, std::pair<Time, Time>> span;
  std::map<DroneId, double> gap;
  std::map<DroneId, const GroundTruthSample*> last;
  for (const GroundTruthSample& s : groundtruth) {
    span.try_emplace(s.drone, s.t, s.t).first->second.second = s.t;
    if (last.count(s.drone)) gap[s.drone] = std::max(gap[s.drone], s.t - last[s.drone]->t);
    last[s.drone] = &s;
  }
  std::string text;
  for (const auto& [id, sp] : span) {
    text += fmt::format("{}{}: {:.1f}–{:.1f} s (longest gap {:.2f} s)", text.empty() ? "" : "; ",
                        id, sp.first, sp.second, gap[id]);
  }
  return text;
}

}  // namespace

Eigen::Matrix3d RangeBearingCovariance(double r, double b, double sigma_r, double sigma_b,
                                       double sigma_z) {
  Eigen::Matrix2d J;
  J << std::cos(b), -r * std::sin(b), std::sin(b), r * std::cos(b);
  const Eigen::Matrix2d S = Eigen::Vector2d(sigma_r * sigma_r, sigma_b * sigma_b).asDiagonal();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov.topLeftCorner<2, 2>() = J * S * J.transpose();
  cov(2, 2) = sigma_z * sigma_z;
  return cov;
}

ImportResult ImportMrclam(const MrclamOptions& o) {
  CheckNoise(o.noise);
  const fs::path dir = DatasetDir(o);
  const std::vector<DroneId> robots = FindRobots(dir);
  const std::map<int, int> subject_of = ReadBarcodes(dir / "Barcodes.dat");

  ImportResult result;
  ImportReport& report = result.report;
  report.dataset = "UTIAS MRCLAM";
  report.sequence = dir.filename().string();
  SwarmLog& log = result.log;

  MrclamStreams s;
  ReadStreams(o, dir, robots, subject_of, s, log);
  const Time t0 = TimeOrigin(log, s);
  for (GroundTruthSample& g : log.groundtruth) g.t = Shift(g.t, t0);
  CleanGroundTruth(log.groundtruth, s.gt_stats);

  Progress(o, 0.75, "integrating odometry");
  IntegrateAll(o, t0, s, log);
  StreamStats uwb_stats("camera ranges as UWB");
  BuildDetections(o, t0, s, log, uwb_stats);

  if (o.max_duration_s > 0) CropLog(log, EarliestTime(log) + o.max_duration_s);

  FillMeta(o, robots, t0, report.sequence, log.meta);
  FillReportStreams(o, robots, log, s, uwb_stats, report);

  Progress(o, 0.9, "checking against ground truth");
  const TruthTrack truth(log.groundtruth, 0.5);
  AddDetectionNotes(o.noise, log, truth, report);
  AddOdometryNotes(robots, log, truth, s.max_odo_gap, report);
  report.notes.push_back("ground truth spans: " + GroundTruthSpans(log.groundtruth));
  const size_t outside =
      CountOutsideVio(log.detections, log.vio, [](const Detection& d) { return d.observer; });
  if (outside > 0) {
    report.notes.push_back(
        fmt::format("{} detections lie outside their observer's odometry time span", outside));
  }
  Progress(o, 1.0, "done");
  return result;
}

}  // namespace swarmfuse::importers
