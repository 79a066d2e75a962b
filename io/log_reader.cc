#include "io/log_reader.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <utility>

#include "io/csv_reader.h"
#include "io/detection_frame.h"
#include "io/log_format.h"
#include "io/meta_yaml.h"
#include "io/time_order.h"

namespace swarmfuse::io {
namespace {

namespace fs = std::filesystem;

// Shared state while loading one log.
struct Context {
  const fs::path& dir;
  const ReadOptions& options;
  IssueSink& sink;
  // Ids from meta.yaml; nullopt when meta is unusable (ids then unchecked, so
  // ValidateLog still finds the CSV problems).
  std::optional<std::set<DroneId>> drones;
  std::optional<LogMeta> meta;
  MetaYamlInfo meta_info;
  // Time order per file (by file name), kept for the log-span check.
  std::map<std::string, TimeOrder> orders;

  TimeOrder& Order(const char* file, const char* who) {
    return orders.try_emplace(Path(file), who).first->second;
  }

  std::string Path(const char* name) const { return (dir / name).string(); }

  bool CheckDrone(CsvReader& r, int col, int id, bool allow_anonymous = false) const {
    if (allow_anonymous && id == kAnonymousDrone) return true;
    if (!drones || drones->count(id)) return true;
    r.Error(col,
            fmt::format("unknown drone id {}; meta.yaml lists {}{}", id, fmt::join(*drones, ", "),
                        allow_anonymous ? " (or -1 for an unidentified target)" : ""));
    return false;
  }

  int AntennaCount(DroneId id) const {
    if (!meta) return 1 << 30;
    const auto it = meta->antennas.find(id);
    return it == meta->antennas.end() ? 1 : static_cast<int>(it->second.size());
  }
};

// Reads qx..qw at `cols`, checks the norm, normalizes when not already unit.
bool GetQuaternion(CsvReader& r, const int cols[4], double tolerance, Eigen::Quaterniond& q) {
  double c[4];
  for (int i = 0; i < 4; ++i) {
    if (!r.GetDouble(cols[i], c[i])) return false;
  }
  q = Eigen::Quaterniond(c[3], c[0], c[1], c[2]);
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) <= tolerance)) {
    r.Error(std::string("qx,qy,qz,qw"),
            fmt::format("quaternion norm is {}, expected 1 (tolerance {})", norm, tolerance));
    return false;
  }
  // Leaves written unit quaternions bit-exact; fixes rounded ones.
  if (std::abs(norm - 1.0) > 1e-9) q.normalize();
  return true;
}

// Opens a CSV file of the log. nullopt if absent (reported when required)
// or when its header is unusable.
std::optional<CsvReader> OpenCsv(Context& ctx, const char* name, bool required) {
  const std::string path = ctx.Path(name);
  std::error_code ec;
  if (!fs::exists(ctx.dir / name, ec)) {
    if (required) ctx.sink.Error({path, 0, "", "required file is missing"});
    return std::nullopt;
  }
  std::optional<std::string> text = ReadFileText(ctx.dir / name);
  if (!text) {
    ctx.sink.Error({path, 0, "", "cannot read the file"});
    return std::nullopt;
  }
  std::optional<CsvReader> r(std::in_place, path, std::move(*text), ctx.sink);
  if (!r->ReadHeader()) return std::nullopt;
  return r;
}

// Finds all `names`, reporting each missing one. False if any is missing.
bool RequireAll(CsvReader& r, std::initializer_list<const char*> names, int* cols) {
  bool ok = true;
  for (const char* name : names) {
    *cols = r.Require(name);
    ok = ok && *cols >= 0;
    ++cols;
  }
  return ok;
}

// Columns shared by groundtruth.csv and vio.csv.
struct PoseColumns {
  int t, drone, p[3], q[4];
};

bool RequirePose(CsvReader& r, PoseColumns& c) {
  int cols[9];
  if (!RequireAll(r, {"t", "drone", "x", "y", "z", "qx", "qy", "qz", "qw"}, cols)) return false;
  c.t = cols[0];
  c.drone = cols[1];
  std::copy(cols + 2, cols + 5, c.p);
  std::copy(cols + 5, cols + 9, c.q);
  return true;
}

// Reads the pose columns of the current row into (t, drone, p, q).
bool GetPose(Context& ctx, CsvReader& r, const PoseColumns& c, TimeOrder& order, Time& t,
             DroneId& drone, Eigen::Vector3d& p, Eigen::Quaterniond& q) {
  return r.GetDouble(c.t, t, kMaxAbsTimeS) && r.GetInt(c.drone, drone) &&
         ctx.CheckDrone(r, c.drone, drone) && r.GetDouble(c.p[0], p.x(), kMaxAbsPositionM) &&
         r.GetDouble(c.p[1], p.y(), kMaxAbsPositionM) &&
         r.GetDouble(c.p[2], p.z(), kMaxAbsPositionM) &&
         GetQuaternion(r, c.q, ctx.options.quaternion_norm_tolerance, q) &&
         order.Check(r, c.t, drone, t);
}

std::vector<GroundTruthSample> ReadGroundTruth(Context& ctx) {
  std::vector<GroundTruthSample> out;
  std::optional<CsvReader> r = OpenCsv(ctx, kGroundTruthFile, /*required=*/false);
  if (!r) return out;
  r->WarnUnknownColumns({"t", "drone", "x", "y", "z", "qx", "qy", "qz", "qw"});
  PoseColumns c;
  if (!RequirePose(*r, c)) return out;
  out.reserve(r->size_bytes() / 100);  // ~170 bytes a row when written
  TimeOrder& order = ctx.Order(kGroundTruthFile, "drone");
  while (r->Next()) {
    GroundTruthSample s;
    if (GetPose(ctx, *r, c, order, s.t, s.drone, s.p, s.q)) out.push_back(s);
  }
  return out;
}

// A frontend track id: >= 0, or an empty field (none).
bool GetTrack(CsvReader& r, int col, int& track) {
  if (col < 0 || r.Field(col).empty()) return true;
  if (!r.GetInt(col, track)) return false;
  if (track < 0) {
    r.Error(col, fmt::format("track id must be >= 0 (or empty), got {}", track));
    return false;
  }
  return true;
}

// The renderer's truth of frontend detections (optional, like groundtruth.csv).
std::vector<DetectionTruth> ReadDetectionTruth(Context& ctx) {
  std::vector<DetectionTruth> out;
  std::optional<CsvReader> r = OpenCsv(ctx, kDetectionTruthFile, /*required=*/false);
  if (!r) return out;
  r->WarnUnknownColumns({"t", "observer", "track", "drone"});
  int c[4];
  if (!RequireAll(*r, {"t", "observer", "track", "drone"}, c)) return out;
  while (r->Next()) {
    DetectionTruth d;
    if (r->GetDouble(c[0], d.t, kMaxAbsTimeS) && r->GetInt(c[1], d.observer) &&
        ctx.CheckDrone(*r, c[1], d.observer) && r->GetInt(c[2], d.track_id) &&
        GetTrack(*r, c[2], d.track_id) && r->GetInt(c[3], d.drone) &&
        ctx.CheckDrone(*r, c[3], d.drone, /*allow_anonymous=*/true)) {
      out.push_back(d);
    }
  }
  return out;
}

std::vector<VioSample> ReadVio(Context& ctx) {
  std::vector<VioSample> out;
  std::optional<CsvReader> r = OpenCsv(ctx, kVioFile, /*required=*/true);
  if (!r) return out;
  r->WarnUnknownColumns({"t", "drone", "x", "y", "z", "qx", "qy", "qz", "qw", "vx", "vy", "vz"});
  PoseColumns c;
  int v[3];
  const bool pose_ok = RequirePose(*r, c);
  if (!RequireAll(*r, {"vx", "vy", "vz"}, v) || !pose_ok) return out;
  out.reserve(r->size_bytes() / 150);  // ~230 bytes a row when written
  TimeOrder& order = ctx.Order(kVioFile, "drone");
  while (r->Next()) {
    VioSample s;
    if (GetPose(ctx, *r, c, order, s.t, s.drone, s.p, s.q) &&
        r->GetDouble(v[0], s.v.x(), kMaxSpeedMps) && r->GetDouble(v[1], s.v.y(), kMaxSpeedMps) &&
        r->GetDouble(v[2], s.v.z(), kMaxSpeedMps)) {
      out.push_back(s);
    }
  }
  return out;
}

std::vector<UwbRange> ReadUwb(Context& ctx) {
  std::vector<UwbRange> out;
  std::optional<CsvReader> r = OpenCsv(ctx, kUwbFile, /*required=*/false);
  if (!r) return out;
  r->WarnUnknownColumns(
      {"t", "from", "to", "range_m", "std_m", "power_dbm", "from_antenna", "to_antenna"});
  int c[4];
  if (!RequireAll(*r, {"t", "from", "to", "range_m"}, c)) return out;
  const int c_std = r->Find("std_m"), c_power = r->Find("power_dbm");
  const int c_from_ant = r->Find("from_antenna"), c_to_ant = r->Find("to_antenna");
  out.reserve(r->size_bytes() / 40);  // ~60 bytes a row when written
  TimeOrder& order = ctx.Order(kUwbFile, "sender");

  const auto check_antenna = [&](int col, DroneId id, int index) {
    if (index >= 0 && index < ctx.AntennaCount(id)) return true;
    r->Error(col, fmt::format("drone {} has no antenna {} (meta.yaml lists {})", id, index,
                              ctx.AntennaCount(id)));
    return false;
  };
  while (r->Next()) {
    UwbRange u;
    if (!(r->GetDouble(c[0], u.t, kMaxAbsTimeS) && r->GetInt(c[1], u.from) &&
          ctx.CheckDrone(*r, c[1], u.from) && r->GetInt(c[2], u.to) &&
          ctx.CheckDrone(*r, c[2], u.to) && r->GetDouble(c[3], u.range_m, kMaxAbsPositionM) &&
          r->GetOptionalDouble(c_std, u.std_m) && r->GetOptionalDouble(c_power, u.power_dbm) &&
          r->GetOptionalInt(c_from_ant, u.from_antenna) &&
          r->GetOptionalInt(c_to_ant, u.to_antenna))) {
      continue;
    }
    if (u.from == u.to) {
      r->Error(c[2], fmt::format("a range from drone {} to itself", u.from));
      continue;
    }
    if (u.range_m < 0) {
      r->Error(c[3], fmt::format("range must be >= 0, got {}", u.range_m));
      continue;
    }
    if (!std::isnan(u.std_m) && !(u.std_m >= kMinSigmaM && u.std_m <= kMaxSigmaM)) {
      r->Error(c_std, fmt::format("standard deviation must be in [{:g}, {:g}] m, got {}",
                                  kMinSigmaM, kMaxSigmaM, u.std_m));
      continue;
    }
    if (!std::isnan(u.power_dbm) && !(std::abs(u.power_dbm) <= kMaxAbsPowerDbm)) {
      r->Error(c_power, fmt::format("received power must be within ±{:g} dBm, got {}",
                                    kMaxAbsPowerDbm, u.power_dbm));
      continue;
    }
    if (!check_antenna(c_from_ant, u.from, u.from_antenna) ||
        !check_antenna(c_to_ant, u.to, u.to_antenna) || !order.Check(*r, c[0], u.from, u.t)) {
      continue;
    }
    out.push_back(u);
  }
  return out;
}

// height.csv (optional): a downward range sensor per drone.
std::vector<HeightSample> ReadHeights(Context& ctx) {
  std::vector<HeightSample> out;
  std::optional<CsvReader> r = OpenCsv(ctx, kHeightFile, /*required=*/false);
  if (!r) return out;
  r->WarnUnknownColumns({"t", "drone", "range_m", "std_m"});
  int c[3];
  if (!RequireAll(*r, {"t", "drone", "range_m"}, c)) return out;
  const int c_std = r->Find("std_m");
  TimeOrder& order = ctx.Order(kHeightFile, "drone");
  while (r->Next()) {
    HeightSample h;
    if (!(r->GetDouble(c[0], h.t, kMaxAbsTimeS) && r->GetInt(c[1], h.drone) &&
          ctx.CheckDrone(*r, c[1], h.drone) && r->GetDouble(c[2], h.range_m, kMaxAbsPositionM) &&
          r->GetOptionalDouble(c_std, h.std_m))) {
      continue;
    }
    if (h.range_m < 0) {
      r->Error(c[2], fmt::format("range must be >= 0, got {}", h.range_m));
    } else if (!std::isnan(h.std_m) && !(h.std_m >= kMinSigmaM && h.std_m <= kMaxSigmaM)) {
      r->Error(c_std, fmt::format("standard deviation must be in [{:g}, {:g}] m, got {}",
                                  kMinSigmaM, kMaxSigmaM, h.std_m));
    } else if (order.Check(*r, c[0], h.drone, h.t)) {
      out.push_back(h);
    }
  }
  return out;
}

// The columns of detections.csv that a row is read from.
struct DetectionColumns {
  int c[6];  // t, observer, target, x, y, z
  // Uncertainty: a full covariance (6 columns) or line-of-sight sigmas (2).
  int cov[6];
  bool sigmas = false;
  int box[4];
  bool any_box = false;
  int track = -1;  // optional
};

// Finds the columns; reports and returns false when the header is unusable.
bool FindDetectionColumns(CsvReader& r, DetectionColumns& dc) {
  bool ok = RequireAll(r, {"t", "observer", "target", "x", "y", "z"}, dc.c);
  static constexpr const char* kCovNames[6] = {"c_xx", "c_xy", "c_xz", "c_yy", "c_yz", "c_zz"};
  bool any_cov = false;
  for (int i = 0; i < 6; ++i) {
    dc.cov[i] = r.Find(kCovNames[i]);
    any_cov = any_cov || dc.cov[i] >= 0;
  }
  dc.sigmas = r.Find("sigma_depth_m") >= 0 || r.Find("sigma_bearing_rad") >= 0;
  if (any_cov && dc.sigmas) {
    r.sink().Error({r.file(), r.header_line(), "sigma_depth_m",
                    "give either the covariance c_xx..c_zz or sigma_depth_m and "
                    "sigma_bearing_rad, not both"});
    ok = false;
  } else if (dc.sigmas) {
    ok = RequireAll(r, {"sigma_depth_m", "sigma_bearing_rad"}, dc.cov) && ok;
  } else if (any_cov) {
    ok = RequireAll(r, {"c_xx", "c_xy", "c_xz", "c_yy", "c_yz", "c_zz"}, dc.cov) && ok;
  } else {
    r.sink().Error({r.file(), r.header_line(), "c_xx",
                    "required column is missing: give the covariance c_xx..c_zz or "
                    "sigma_depth_m and sigma_bearing_rad"});
    ok = false;
  }
  // Bounding box: all four columns or none.
  dc.any_box = r.Find("u") >= 0 || r.Find("v") >= 0 || r.Find("w") >= 0 || r.Find("h") >= 0;
  if (dc.any_box) ok = RequireAll(r, {"u", "v", "w", "h"}, dc.box) && ok;
  dc.track = r.Find("track");
  return ok;
}

// The covariance of the current row into d.cov, from either form.
bool GetDetectionCovariance(CsvReader& r, const DetectionColumns& dc, Detection& d) {
  static const std::string kCovColumns = "c_xx,c_xy,c_xz,c_yy,c_yz,c_zz";
  if (dc.sigmas) {
    double sd, sb;
    if (!r.GetDouble(dc.cov[0], sd) || !r.GetDouble(dc.cov[1], sb)) return false;
    if (!(sd > 0) || !(sb > 0)) {
      r.Error(sd > 0 ? dc.cov[1] : dc.cov[0],
              fmt::format("sigma must be > 0, got {}", sd > 0 ? sb : sd));
      return false;
    }
    if (!(sd <= kMaxSigmaM) || !(sb <= kMaxSigmaBearingRad)) {
      r.Error(sd <= kMaxSigmaM ? dc.cov[1] : dc.cov[0],
              fmt::format("sigma beyond the plausibility limit ({:g} m, {:g} rad)", kMaxSigmaM,
                          kMaxSigmaBearingRad));
      return false;
    }
    if (!(d.p.norm() > 0)) {
      r.Error(std::string("x,y,z"),
              "a detection at the observer's origin has no line of sight for its sigmas");
      return false;
    }
    d.cov = LineOfSightCovariance(d.p, sd, sb);
  } else {
    double e[6];
    for (int i = 0; i < 6; ++i) {
      if (!r.GetDouble(dc.cov[i], e[i])) return false;
    }
    d.cov << e[0], e[1], e[2], e[1], e[3], e[4], e[2], e[4], e[5];
    if (d.cov.llt().info() != Eigen::Success) {
      r.Error(kCovColumns, "covariance is not positive definite");
      return false;
    }
  }
  // A σ of 1e150 m (or 1e-150 m) squares to inf (or 0) in the estimator.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(d.cov, Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues()[0], hi = eig.eigenvalues()[2];
  if (!(lo >= kMinSigmaM * kMinSigmaM && hi <= kMaxSigmaM * kMaxSigmaM)) {
    r.Error(dc.sigmas ? std::string("sigma_depth_m,sigma_bearing_rad") : kCovColumns,
            fmt::format("covariance σ from {:.3g} to {:.3g} m; each axis must be within [{:g}, "
                        "{:g}] m (docs/log-format.md, Limits)",
                        std::sqrt(std::max(lo, 0.0)), std::sqrt(hi), kMinSigmaM, kMaxSigmaM));
    return false;
  }
  return true;
}

// The optional bounding box of the current row into d.bbox.
bool GetBoundingBox(CsvReader& r, const DetectionColumns& dc, Detection& d) {
  if (!dc.any_box) return true;
  int empty = 0;
  for (int i = 0; i < 4; ++i) empty += r.Field(dc.box[i]).empty();
  if (empty == 4) return true;
  if (empty != 0) {
    r.Error(std::string("u,v,w,h"), "bounding box must have all of u, v, w, h or none");
    return false;
  }
  BoundingBox b;
  if (!(r.GetDouble(dc.box[0], b.u, kMaxPixels) && r.GetDouble(dc.box[1], b.v, kMaxPixels) &&
        r.GetDouble(dc.box[2], b.w, kMaxPixels) && r.GetDouble(dc.box[3], b.h, kMaxPixels))) {
    return false;
  }
  if (b.w < 0 || b.h < 0) {
    r.Error(b.w < 0 ? dc.box[2] : dc.box[3], "bounding box size must be >= 0");
    return false;
  }
  d.bbox = b;
  return true;
}

// A camera-frame detection into the observer's yaw-aligned frame.
bool ToYawAligned(Context& ctx, CsvReader& r, int col_t, const AttitudeTrack& attitude,
                  Detection& d) {
  const auto q = attitude.At(d.observer, d.t);
  if (!q) {
    const auto span = attitude.Span(d.observer);
    r.Error(col_t, span ? fmt::format("no VIO of observer {} at t = {} to convert the camera "
                                      "frame detection (its VIO spans [{}, {}])",
                                      d.observer, d.t, span->first, span->second)
                        : fmt::format("no VIO of observer {} to convert the camera frame "
                                      "detection",
                                      d.observer));
    return false;
  }
  CameraToYawAligned(*ctx.meta->camera, *q, d.p, d.cov);
  return true;
}

// detections.csv with rows needs meta.yaml to say their frame: with a
// default, a meta.yaml cut short or with a misspelt key read camera-frame
// detections as yaw-aligned without a word.
bool CheckDetectionFrameGiven(Context& ctx, CsvReader& r) {
  if (!ctx.meta || ctx.meta_info.has_detection_frame) return true;
  ctx.sink.Error({ctx.Path(kMetaFile), 0, "detection_frame",
                  fmt::format("required key is missing: {} has detections (line {}), so say "
                              "their frame: yaw_aligned_body or camera",
                              r.file(), r.line())});
  return false;
}

std::vector<Detection> ReadDetections(Context& ctx, const std::vector<VioSample>& vio) {
  std::vector<Detection> out;
  std::optional<CsvReader> r = OpenCsv(ctx, kDetectionsFile, /*required=*/false);
  if (!r) return out;
  r->WarnUnknownColumns({"t", "observer", "target", "x", "y", "z", "c_xx", "c_xy", "c_xz", "c_yy",
                         "c_yz", "c_zz", "sigma_depth_m", "sigma_bearing_rad", "u", "v", "w", "h",
                         "track"});
  DetectionColumns dc;
  if (!FindDetectionColumns(*r, dc)) return out;
  const int* c = dc.c;

  const bool camera_frame = ctx.meta && ctx.meta->detection_frame == DetectionFrame::kCamera;
  std::optional<AttitudeTrack> attitude;
  if (camera_frame) attitude.emplace(vio);
  out.reserve(r->size_bytes() / 200);  // ~300 bytes a row when written
  TimeOrder& order = ctx.Order(kDetectionsFile, "observer");
  bool frame_checked = false;

  while (r->Next()) {
    if (!frame_checked) {
      frame_checked = true;
      if (!CheckDetectionFrameGiven(ctx, *r)) return out;
    }
    Detection d;
    if (!(r->GetDouble(c[0], d.t, kMaxAbsTimeS) && r->GetInt(c[1], d.observer) &&
          ctx.CheckDrone(*r, c[1], d.observer) && r->GetInt(c[2], d.target) &&
          ctx.CheckDrone(*r, c[2], d.target, /*allow_anonymous=*/true) &&
          r->GetDouble(c[3], d.p.x(), kMaxAbsPositionM) &&
          r->GetDouble(c[4], d.p.y(), kMaxAbsPositionM) &&
          r->GetDouble(c[5], d.p.z(), kMaxAbsPositionM))) {
      continue;
    }
    if (d.target == d.observer) {
      r->Error(c[2], fmt::format("drone {} detects itself", d.observer));
      continue;
    }
    if (!GetDetectionCovariance(*r, dc, d) || !GetBoundingBox(*r, dc, d) ||
        !GetTrack(*r, dc.track, d.track_id) || !order.Check(*r, c[0], d.observer, d.t)) {
      continue;
    }
    if (camera_frame && ctx.meta->camera && !ToYawAligned(ctx, *r, c[0], *attitude, d)) continue;
    out.push_back(std::move(d));
  }
  return out;
}

// Median VIO stamp: the log's time anchor, robust to a few corrupt stamps.
std::optional<Time> MedianVioTime(const std::vector<VioSample>& vio) {
  if (vio.empty()) return std::nullopt;
  std::vector<Time> t(vio.size());
  for (size_t i = 0; i < vio.size(); ++i) t[i] = vio[i].t;
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

// Every stamp within kMaxLogSpanS of the median VIO stamp. With each
// sender's order checked, its first and last rows are its extremes, so a
// single corrupt stamp (which made the replay step at 100 Hz up to 1e12 s)
// is found at its line.
void CheckLogSpan(Context& ctx, const std::vector<VioSample>& vio) {
  const std::optional<Time> anchor = MedianVioTime(vio);
  if (!anchor) return;
  const auto check = [&](const std::string& file, const TimeOrder::Stamp& stamp) {
    if (std::abs(stamp.t - *anchor) <= kMaxLogSpanS) return;
    ctx.sink.Error({file, stamp.line, "t",
                    fmt::format("t = {} is {:.3g} s from the log's median VIO time {}; every "
                                "stamp must lie within {:g} s of it (a corrupt stamp?)",
                                stamp.t, std::abs(stamp.t - *anchor), *anchor, kMaxLogSpanS)});
  };
  for (const auto& [file, order] : ctx.orders) {
    for (const auto& [id, first] : order.first()) {
      const TimeOrder::Stamp& last = order.last().at(id);
      check(file, first);
      if (last.line != first.line) check(file, last);
    }
  }
}

// Stable sort by (t, id): file order breaks ties. Skipped when sorted.
template <typename Row, typename Key>
void SortRows(std::vector<Row>& rows, Key key) {
  const auto less = [&](const Row& a, const Row& b) { return key(a) < key(b); };
  if (!std::is_sorted(rows.begin(), rows.end(), less)) {
    std::stable_sort(rows.begin(), rows.end(), less);
  }
}

SwarmLog LoadLog(const fs::path& dir, const ReadOptions& options, IssueSink& sink) {
  SwarmLog log;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    sink.Error({dir.string(), 0, "",
                fs::exists(dir, ec) ? "not a directory; a log is a directory"
                                    : "log directory does not exist"});
    return log;
  }
  Context ctx{dir, options, sink, std::nullopt, std::nullopt, {}, {}};
  const std::string meta_path = ctx.Path(kMetaFile);
  if (std::optional<std::string> text = ReadFileText(dir / kMetaFile)) {
    // Meta errors carry "meta.yaml"; give them the path like the CSV errors.
    IssueSink meta_sink = IssueSink::Collecting(1 << 20);
    ctx.meta = ParseMetaYaml(*text, meta_sink, &ctx.meta_info);
    for (LogIssue issue : meta_sink.errors()) {
      issue.file = meta_path;
      sink.Error(std::move(issue));
    }
    for (LogIssue issue : meta_sink.warnings()) {
      issue.file = meta_path;
      sink.Warning(std::move(issue));
    }
    if (ctx.meta) {
      ctx.drones.emplace(NodeIds(*ctx.meta));
      log.meta = *ctx.meta;
    }
  } else {
    sink.Error({meta_path, 0, "",
                fs::exists(dir / kMetaFile, ec) ? "cannot read the file"
                : fs::exists(dir / kVioFile, ec)
                    ? "required file is missing (a write that was interrupted? the log "
                      "writer writes it last)"
                    : "required file is missing"});
  }

  if (options.load_groundtruth) {
    log.groundtruth = ReadGroundTruth(ctx);
    log.detection_truth = ReadDetectionTruth(ctx);
  }
  log.vio = ReadVio(ctx);
  log.uwb = ReadUwb(ctx);
  log.detections = ReadDetections(ctx, log.vio);
  log.heights = ReadHeights(ctx);
  CheckLogSpan(ctx, log.vio);

  SortRows(log.groundtruth,
           [](const GroundTruthSample& s) { return std::make_pair(s.t, s.drone); });
  SortRows(log.vio, [](const VioSample& s) { return std::make_pair(s.t, s.drone); });
  SortRows(log.uwb, [](const UwbRange& u) { return std::make_tuple(u.t, u.from, u.to); });
  SortRows(log.heights, [](const HeightSample& h) { return std::make_pair(h.t, h.drone); });
  SortRows(log.detections,
           [](const Detection& d) { return std::make_tuple(d.t, d.observer, d.target); });
  return log;
}

}  // namespace

SwarmLog ReadLog(const fs::path& dir, const ReadOptions& options) {
  IssueSink sink = IssueSink::Throwing(options.on_warning);
  return LoadLog(dir, options, sink);
}

ValidationReport ValidateLog(const fs::path& dir, const ValidateOptions& options) {
  IssueSink sink = IssueSink::Collecting(options.max_errors_per_file);
  SwarmLog log = LoadLog(dir, options.read, sink);
  ValidationReport report;
  report.errors = sink.errors();
  report.warnings = sink.warnings();
  report.suppressed_errors = sink.suppressed_errors();
  report.suppressed_warnings = sink.suppressed_warnings();
  if (report.ok()) report.summary = SummarizeLog(log);
  return report;
}

}  // namespace swarmfuse::io
