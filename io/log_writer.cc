#include "io/log_writer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "io/atomic_file.h"
#include "io/detection_frame.h"
#include "io/log_error.h"
#include "io/log_format.h"
#include "io/meta_yaml.h"

namespace swarmfuse::io {
namespace {

namespace fs = std::filesystem;

// Indices of `rows` stable-sorted by key(row), so ties keep input order.
template <typename Row, typename Key>
std::vector<size_t> SortedOrder(const std::vector<Row>& rows, Key key) {
  std::vector<size_t> order(rows.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return key(rows[a]) < key(rows[b]); });
  return order;
}

// One row: appends fields separated by commas and ends the line when it goes
// out of scope. Refuses what the reader would reject (non-finite numbers,
// ids missing from meta), so a written log reads back.
class Line {
 public:
  Line(fmt::memory_buffer& buf, const char* file, int line, const std::set<DroneId>& drones)
      : buf_(buf), file_(file), line_(line), drones_(drones) {}
  ~Line() { buf_.push_back('\n'); }

  Line& Id(const char* column, DroneId id, bool allow_anonymous = false) {
    if (!drones_.count(id) && !(allow_anonymous && id == kAnonymousDrone)) {
      throw LogError({file_, line_, column,
                      fmt::format("drone id {} is not in meta.drones or meta.anchors", id)});
    }
    return Int(id);
  }

  Line& Num(const char* column, double x) {
    if (!std::isfinite(x)) {
      throw LogError({file_, line_, column, fmt::format("cannot write non-finite value {}", x)});
    }
    Sep();
    fmt::format_to(std::back_inserter(buf_), "{}", x);
    return *this;
  }
  // NaN means unknown and is written as an empty field.
  Line& Optional(const char* column, double x) {
    if (std::isnan(x)) {
      Sep();
      return *this;
    }
    return Num(column, x);
  }
  // x, y, z, qx, qy, qz, qw: the pose columns of vio.csv and groundtruth.csv.
  Line& Pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    return Num("x", p.x())
        .Num("y", p.y())
        .Num("z", p.z())
        .Num("qx", q.x())
        .Num("qy", q.y())
        .Num("qz", q.z())
        .Num("qw", q.w());
  }
  Line& Int(int x) {
    Sep();
    fmt::format_to(std::back_inserter(buf_), "{}", x);
    return *this;
  }
  Line& Empty() {
    Sep();
    return *this;
  }

 private:
  void Sep() {
    if (!first_) buf_.push_back(',');
    first_ = false;
  }
  fmt::memory_buffer& buf_;
  const char* file_;
  int line_;
  const std::set<DroneId>& drones_;
  bool first_ = true;
};

std::string FormatVio(const std::vector<VioSample>& vio, const std::set<DroneId>& drones) {
  fmt::memory_buffer buf;
  buf.reserve(vio.size() * 240 + 64);
  fmt::format_to(std::back_inserter(buf), "t,drone,x,y,z,qx,qy,qz,qw,vx,vy,vz\n");
  const auto order =
      SortedOrder(vio, [](const VioSample& s) { return std::make_pair(s.t, s.drone); });
  int line = 1;
  for (size_t i : order) {
    const VioSample& s = vio[i];
    Line(buf, kVioFile, ++line, drones)
        .Num("t", s.t)
        .Id("drone", s.drone)
        .Pose(s.p, s.q)
        .Num("vx", s.v.x())
        .Num("vy", s.v.y())
        .Num("vz", s.v.z());
  }
  return fmt::to_string(buf);
}

std::string FormatGroundTruth(const std::vector<GroundTruthSample>& gt,
                              const std::set<DroneId>& drones) {
  fmt::memory_buffer buf;
  buf.reserve(gt.size() * 180 + 64);
  fmt::format_to(std::back_inserter(buf), "t,drone,x,y,z,qx,qy,qz,qw\n");
  const auto order =
      SortedOrder(gt, [](const GroundTruthSample& s) { return std::make_pair(s.t, s.drone); });
  int line = 1;
  for (size_t i : order) {
    const GroundTruthSample& s = gt[i];
    Line(buf, kGroundTruthFile, ++line, drones).Num("t", s.t).Id("drone", s.drone).Pose(s.p, s.q);
  }
  return fmt::to_string(buf);
}

std::string FormatUwb(const std::vector<UwbRange>& uwb, const std::set<DroneId>& drones) {
  // Optional columns appear only when some row uses them.
  bool has_std = false, has_power = false, has_antenna = false;
  for (const UwbRange& r : uwb) {
    has_std = has_std || !std::isnan(r.std_m);
    has_power = has_power || !std::isnan(r.power_dbm);
    has_antenna = has_antenna || r.from_antenna != 0 || r.to_antenna != 0;
  }
  fmt::memory_buffer buf;
  buf.reserve(uwb.size() * 90 + 64);
  fmt::format_to(std::back_inserter(buf), "t,from,to,range_m{}{}{}\n", has_std ? ",std_m" : "",
                 has_power ? ",power_dbm" : "", has_antenna ? ",from_antenna,to_antenna" : "");
  const auto order =
      SortedOrder(uwb, [](const UwbRange& r) { return std::make_tuple(r.t, r.from, r.to); });
  int line = 1;
  for (size_t i : order) {
    const UwbRange& r = uwb[i];
    Line l(buf, kUwbFile, ++line, drones);
    l.Num("t", r.t).Id("from", r.from).Id("to", r.to).Num("range_m", r.range_m);
    if (has_std) l.Optional("std_m", r.std_m);
    if (has_power) l.Optional("power_dbm", r.power_dbm);
    if (has_antenna) l.Int(r.from_antenna).Int(r.to_antenna);
  }
  return fmt::to_string(buf);
}

std::string FormatDetections(const SwarmLog& log, const std::set<DroneId>& drones) {
  const std::vector<Detection>& dets = log.detections;
  const bool camera_frame = log.meta.detection_frame == DetectionFrame::kCamera;
  if (camera_frame && !log.meta.camera && !dets.empty()) {
    throw LogError({kMetaFile, 0, "camera",
                    "detection_frame is 'camera' but the log has no camera extrinsics"});
  }
  std::optional<AttitudeTrack> attitude;
  if (camera_frame) attitude.emplace(log.vio);
  bool has_bbox = false, has_track = false;
  for (const Detection& d : dets) {
    has_bbox = has_bbox || d.bbox.has_value();
    has_track = has_track || d.track_id != kNoTrack;
  }

  fmt::memory_buffer buf;
  buf.reserve(dets.size() * 330 + 128);
  fmt::format_to(std::back_inserter(buf),
                 "t,observer,target,x,y,z,c_xx,c_xy,c_xz,c_yy,c_yz,c_zz{}{}\n",
                 has_bbox ? ",u,v,w,h" : "", has_track ? ",track" : "");
  const auto order = SortedOrder(
      dets, [](const Detection& d) { return std::make_tuple(d.t, d.observer, d.target); });
  int line = 1;
  for (size_t i : order) {
    const Detection& d = dets[i];
    ++line;
    Eigen::Vector3d p = d.p;
    Eigen::Matrix3d c = d.cov;
    if (camera_frame) {
      const auto q = attitude->At(d.observer, d.t);
      if (!q) {
        throw LogError({kDetectionsFile, line, "t",
                        fmt::format("no VIO of observer {} around t = {} to rotate the "
                                    "detection into the camera frame",
                                    d.observer, d.t)});
      }
      YawAlignedToCamera(*log.meta.camera, *q, p, c);
    }
    Line l(buf, kDetectionsFile, line, drones);
    l.Num("t", d.t).Id("observer", d.observer).Id("target", d.target, /*allow_anonymous=*/true);
    l.Num("x", p.x()).Num("y", p.y()).Num("z", p.z());
    l.Num("c_xx", c(0, 0)).Num("c_xy", c(0, 1)).Num("c_xz", c(0, 2));
    l.Num("c_yy", c(1, 1)).Num("c_yz", c(1, 2)).Num("c_zz", c(2, 2));
    if (has_bbox) {
      if (d.bbox) {
        l.Num("u", d.bbox->u).Num("v", d.bbox->v).Num("w", d.bbox->w).Num("h", d.bbox->h);
      } else {
        l.Empty().Empty().Empty().Empty();
      }
    }
    if (has_track && d.track_id == kNoTrack) l.Empty();
    if (has_track && d.track_id != kNoTrack) l.Int(d.track_id);
  }
  return fmt::to_string(buf);
}

std::string FormatDetectionTruth(const std::vector<DetectionTruth>& truth,
                                 const std::set<DroneId>& drones) {
  fmt::memory_buffer buf;
  fmt::format_to(std::back_inserter(buf), "t,observer,track,drone\n");
  const auto order = SortedOrder(
      truth, [](const DetectionTruth& d) { return std::make_tuple(d.t, d.observer, d.track_id); });
  int line = 1;
  for (size_t i : order) {
    const DetectionTruth& d = truth[i];
    Line(buf, kDetectionTruthFile, ++line, drones)
        .Num("t", d.t)
        .Id("observer", d.observer)
        .Int(d.track_id)
        .Id("drone", d.drone, /*allow_anonymous=*/true);
  }
  return fmt::to_string(buf);
}

// height.csv: written only when the log has heights (it is optional).
std::string FormatHeights(const std::vector<HeightSample>& heights,
                          const std::set<DroneId>& drones) {
  bool has_std = false;
  for (const HeightSample& h : heights) has_std = has_std || !std::isnan(h.std_m);
  fmt::memory_buffer buf;
  buf.reserve(heights.size() * 40 + 32);
  fmt::format_to(std::back_inserter(buf), "t,drone,range_m{}\n", has_std ? ",std_m" : "");
  const auto order =
      SortedOrder(heights, [](const HeightSample& h) { return std::make_pair(h.t, h.drone); });
  int line = 1;
  for (size_t i : order) {
    const HeightSample& h = heights[i];
    Line l(buf, kHeightFile, ++line, drones);
    l.Num("t", h.t).Id("drone", h.drone).Num("range_m", h.range_m);
    if (has_std) l.Optional("std_m", h.std_m);
  }
  return fmt::to_string(buf);
}

}  // namespace

void WriteLog(const SwarmLog& log, const fs::path& dir) {
  // Format everything first so a bad log leaves no half-written directory.
  std::string meta, vio, uwb, dets, gt, det_truth, heights;
  try {
    const std::set<DroneId> drones = NodeIds(log.meta);
    meta = FormatMetaYaml(log.meta);
    vio = FormatVio(log.vio, drones);
    uwb = FormatUwb(log.uwb, drones);
    dets = FormatDetections(log, drones);
    if (!log.groundtruth.empty()) gt = FormatGroundTruth(log.groundtruth, drones);
    if (!log.detection_truth.empty()) det_truth = FormatDetectionTruth(log.detection_truth, drones);
    if (!log.heights.empty()) heights = FormatHeights(log.heights, drones);
  } catch (const LogError& e) {
    LogIssue issue = e.issue();
    issue.file = (dir / issue.file).string();
    throw LogError(std::move(issue));
  }

  // meta.yaml goes first and comes back last: every reader requires it, so a
  // write killed half way leaves a log that `check` refuses, never old and
  // new files that pass for one log. Each file appears whole (atomic_file.h).
  fs::create_directories(dir);
  RemoveStaleTemporaries(dir);
  fs::remove(dir / kMetaFile);
  WriteFileAtomic(dir / kVioFile, vio);
  WriteFileAtomic(dir / kUwbFile, uwb);
  WriteFileAtomic(dir / kDetectionsFile, dets);
  // A stale ground truth (or height) from an earlier write would pass for this log's.
  const auto write_or_remove = [&dir](const char* file, const std::string& text) {
    if (text.empty()) {
      fs::remove(dir / file);
    } else {
      WriteFileAtomic(dir / file, text);
    }
  };
  write_or_remove(kGroundTruthFile, gt);
  write_or_remove(kDetectionTruthFile, det_truth);
  write_or_remove(kHeightFile, heights);
  WriteFileAtomic(dir / kMetaFile, meta);
}

}  // namespace swarmfuse::io
