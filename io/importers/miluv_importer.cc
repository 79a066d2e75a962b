#include "io/importers/miluv_importer.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "core/version.h"
#include "io/csv_reader.h"
#include "io/importers/dataset_paths.h"
#include "io/importers/import_util.h"
#include "io/importers/miluv_config.h"
#include "io/importers/stream_cleaning.h"
#include "io/importers/table_reader.h"
#include "io/importers/truth_check.h"
#include "io/log_error.h"
#include "io/log_format.h"

namespace swarmfuse::importers {
namespace {

namespace fs = std::filesystem;
using miluv::DroneIdFromName;
using miluv::ReadAnchorIds;
using miluv::ReadConstellation;
using miluv::ReadTags;
using miluv::Tag;
using miluv::TagConfig;

void ReadMocap(const fs::path& path, DroneId drone, std::vector<GroundTruthSample>& out,
               StreamStats& stats) {
  TableReader r(path);
  const int ct = r.Require("timestamp");
  const int cp[3] = {r.Require("pose.position.x"), r.Require("pose.position.y"),
                     r.Require("pose.position.z")};
  const int cq[4] = {r.Require("pose.orientation.x"), r.Require("pose.orientation.y"),
                     r.Require("pose.orientation.z"), r.Require("pose.orientation.w")};
  std::vector<GroundTruthSample> rows;
  while (r.Next()) {
    GroundTruthSample s;
    s.drone = drone;
    s.t = r.Stamp(ct);
    for (int i = 0; i < 3; ++i) s.p[i] = r.Double(cp[i], io::kMaxAbsPositionM);
    s.q = Eigen::Quaterniond(r.Double(cq[3]), r.Double(cq[0]), r.Double(cq[1]), r.Double(cq[2]));
    const double norm = s.q.norm();
    if (std::abs(norm - 1.0) > 1e-2) {
      throw r.Error(cq[0], fmt::format("orientation quaternion has norm {}, expected 1", norm));
    }
    s.q.normalize();
    rows.push_back(s);
  }
  stats.read += rows.size();
  stats.out_of_order += CountOutOfOrder(
      rows, [](const auto& s) { return s.t; }, [](const auto& s) { return s.drone; });
  out.insert(out.end(), rows.begin(), rows.end());
}

struct UwbCounts {
  size_t anchor = 0, unknown_id = 0, same_drone = 0, non_finite = 0, negative = 0;
};

// Beyond the log format's limits a value is corrupt: refuse it at its line
// rather than write a log that fails validation (found by fuzz_import_miluv).
void CheckRangeLimits(const TableReader& r, const UwbRange& u, int crange, int cstd, int cpower) {
  r.RequireRangeWithinLimit(crange, u.range_m);
  if (!std::isnan(u.std_m) && !(u.std_m >= io::kMinSigmaM && u.std_m <= io::kMaxSigmaM)) {
    throw r.Error(cstd, fmt::format("expected a std within [{:g}, {:g}] m, got {:g}",
                                    io::kMinSigmaM, io::kMaxSigmaM, u.std_m));
  }
  if (!std::isnan(u.power_dbm) && !(std::abs(u.power_dbm) <= io::kMaxAbsPowerDbm)) {
    throw r.Error(cpower, fmt::format("expected a first-path power within ±{:g} dBm, got {:g}",
                                      io::kMaxAbsPowerDbm, u.power_dbm));
  }
}

// The node and antenna of a uwb_range.csv id: a drone's tag, or an anchor of
// the constellation on kMiluvAnchorNode; nullopt for any other id.
std::optional<Tag> Endpoint(const TagConfig& tags, const std::map<int, int>& anchor_antenna,
                            int id) {
  if (const auto t = tags.tags.find(id); t != tags.tags.end()) return t->second;
  if (const auto a = anchor_antenna.find(id); a != anchor_antenna.end()) {
    return Tag{kMiluvAnchorNode, a->second};
  }
  return std::nullopt;
}

void ReadUwbRanges(const fs::path& path, const TagConfig& tags, const std::set<int>& anchors,
                   const std::map<int, int>& anchor_antenna, bool raw_range,
                   std::vector<UwbRange>& out, StreamStats& stats, UwbCounts& counts) {
  TableReader r(path);
  const int crange = r.Require(raw_range ? "range_raw" : "range");
  const int cfrom = r.Require("from_id"), cto = r.Require("to_id");
  const int ct = r.Require("timestamp");
  const int cstd = r.Find("std"), cfpp1 = r.Find("fpp1"), cfpp2 = r.Find("fpp2");
  std::vector<UwbRange> rows;
  while (r.Next()) {
    ++stats.read;
    const int from_id = r.Int(cfrom), to_id = r.Int(cto);
    const std::optional<Tag> from = Endpoint(tags, anchor_antenna, from_id);
    const std::optional<Tag> to = Endpoint(tags, anchor_antenna, to_id);
    if (!from || !to) {
      const int other = tags.tags.count(from_id) ? to_id : from_id;
      ++(anchors.count(other) || anchors.empty() ? counts.anchor : counts.unknown_id);
      continue;
    }
    if (from->drone == to->drone) {  // two tags of one drone, or two anchors
      ++(from->drone == kMiluvAnchorNode ? counts.anchor : counts.same_drone);
      continue;
    }
    UwbRange u;
    u.from = from->drone;
    u.to = to->drone;
    u.from_antenna = from->antenna;
    u.to_antenna = to->antenna;
    u.t = r.Stamp(ct);
    u.range_m = r.OptionalDouble(crange, kUnknown);
    if (std::isnan(u.range_m)) {
      ++counts.non_finite;
      continue;
    }
    if (u.range_m < 0) {
      ++counts.negative;
      continue;
    }
    const double sd = r.OptionalDouble(cstd, kUnknown);
    u.std_m = sd > 0 ? sd : kUnknown;
    // First-path powers of the two receptions; their mean says how direct
    // the path was (low power: likely non-line-of-sight).
    const double p1 = r.OptionalDouble(cfpp1, kUnknown), p2 = r.OptionalDouble(cfpp2, kUnknown);
    u.power_dbm = std::isnan(p1) ? p2 : std::isnan(p2) ? p1 : 0.5 * (p1 + p2);
    CheckRangeLimits(r, u, crange, cstd, cfpp1 >= 0 ? cfpp1 : cfpp2);
    rows.push_back(u);
  }
  stats.out_of_order += CountOutOfOrder(
      rows, [](const auto& u) { return u.t; }, [](const auto& u) { return u.from; });
  out.insert(out.end(), rows.begin(), rows.end());
}

// σ of height.csv's range against mocap z minus each drone's median offset,
// airborne samples of cirObstacles_3_random_0 pooled (1.4826·MAD; the RMS,
// with obstacle tops and ifo002's uneven readings, is 0.067 m).
constexpr double kHeightStdM = 0.045;
// Below its minimum range the sensor reports 0.29 m (on the ground it reads
// 0.29 m where mocap puts it 0.11–0.13 m up): such readings are dropped.
constexpr double kHeightMinRangeM = 0.3;

// height.csv (optional): a downward range sensor. false when absent.
bool ReadHeights(const fs::path& path, DroneId drone, std::vector<HeightSample>& out,
                 StreamStats& stats) {
  if (!fs::exists(path)) return false;
  TableReader r(path);
  const int ct = r.Require("timestamp"), crange = r.Require("range");
  std::vector<HeightSample> rows;
  size_t too_low = 0, no_value = 0;
  while (r.Next()) {
    ++stats.read;
    HeightSample h;
    h.t = r.Stamp(ct);
    h.drone = drone;
    h.range_m = r.OptionalDouble(crange, kUnknown);
    h.std_m = kHeightStdM;
    if (std::isnan(h.range_m)) {
      ++no_value;
      continue;
    }
    r.RequireRangeWithinLimit(crange, h.range_m);
    if (h.range_m < kHeightMinRangeM) {
      ++too_low;
      continue;
    }
    rows.push_back(h);
  }
  stats.dropped["height below the sensor's minimum range (0.3 m)"] += too_low;
  stats.dropped["no height value"] += no_value;
  stats.out_of_order += CountOutOfOrder(
      rows, [](const auto& h) { return h.t; }, [](const auto& h) { return h.drone; });
  out.insert(out.end(), rows.begin(), rows.end());
  return true;
}

// Checks what uwb_passive.csv would add: ranges between drone tags that the
// two-way files lack. Its own content (reception times at a third tag) is a
// time-difference measurement the log has no row type for.
struct PassiveCheck {
  size_t rows = 0;
  size_t drone_pairs = 0;  // distinct overheard ranges between two drones
  size_t missing = 0;      // of those, not in uwb_range.csv
};

void CheckPassive(const fs::path& path, const TagConfig& tags,
                  const std::set<std::tuple<int, int, long long>>& active, PassiveCheck& check,
                  std::set<std::tuple<int, int, long long>>& seen) {
  if (!fs::exists(path)) return;
  TableReader r(path);
  const int cfrom = r.Require("from_id"), cto = r.Require("to_id");
  const int ct = r.Find("timestamp_n");
  while (r.Next()) {
    ++check.rows;
    const int a = r.Int(cfrom), b = r.Int(cto);
    const auto ta = tags.tags.find(a), tb = tags.tags.find(b);
    if (ct < 0 || ta == tags.tags.end() || tb == tags.tags.end() ||
        ta->second.drone == tb->second.drone) {
      continue;
    }
    const auto key = std::make_tuple(a, b, std::llround(r.Stamp(ct) * 1e6));
    if (!seen.insert(key).second) continue;
    ++check.drone_pairs;
    check.missing += !active.count(key);
  }
}

void Progress(const MiluvOptions& o, double fraction, const std::string& stage) {
  if (o.progress) o.progress(fraction, stage);
}

// The sequence directory: src itself, or src/sequence when src is the root.
fs::path SequenceDir(const MiluvOptions& o) {
  fs::path seq = WithoutTrailingSlash(o.src);
  if (!fs::is_directory(seq)) throw std::runtime_error("MiLUV: not a directory: " + seq.string());
  if (!fs::is_directory(seq / "ifo001") && fs::is_directory(seq / o.sequence)) seq /= o.sequence;
  return seq;
}

// Drones: the tag file's drones whose directory is in the sequence. A drone
// directory without tags is an error: its ranges could not be placed.
std::vector<DroneId> FindDrones(const fs::path& seq, const TagConfig& tags,
                                const fs::path& tags_file) {
  std::vector<DroneId> drones;
  for (const auto& [id, name] : tags.names) {
    if (fs::is_directory(seq / name)) drones.push_back(id);
  }
  for (const auto& entry : fs::directory_iterator(seq)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && DroneIdFromName(name) &&
        !tags.names.count(*DroneIdFromName(name))) {
      throw io::LogError(
          {tags_file.string(), 0, name,
           "the sequence has drone " + name + " but the tag file has no tags for it"});
    }
  }
  if (drones.size() < 2) {
    throw std::runtime_error(
        fmt::format("MiLUV: {} holds {} drone directories (ifo001, …) with "
                    "tags in {}; need at least 2",
                    seq.string(), drones.size(), tags_file.string()));
  }
  return drones;
}

// Reads every drone's mocap.csv, uwb_range.csv and height.csv into the log
// and cleans them.
void ReadStreams(const MiluvOptions& o, const fs::path& seq, const TagConfig& tags,
                 const std::set<int>& anchors, const std::map<int, int>& anchor_antenna,
                 const std::vector<DroneId>& drones, SwarmLog& log, StreamStats& gt_stats,
                 StreamStats& uwb_stats, StreamStats& height_stats,
                 std::vector<std::string>& no_height) {
  UwbCounts counts;
  for (size_t i = 0; i < drones.size(); ++i) {
    const fs::path dir = seq / tags.names.at(drones[i]);
    Progress(o, 0.5 * i / drones.size(), "reading " + tags.names.at(drones[i]));
    ReadMocap(dir / "mocap.csv", drones[i], log.groundtruth, gt_stats);
    ReadUwbRanges(dir / "uwb_range.csv", tags, anchors, anchor_antenna, o.raw_range, log.uwb,
                  uwb_stats, counts);
    if (!ReadHeights(dir / "height.csv", drones[i], log.heights, height_stats)) {
      no_height.push_back(tags.names.at(drones[i]));
    }
  }
  std::stable_sort(log.heights.begin(), log.heights.end(),
                   [](const HeightSample& a, const HeightSample& b) { return a.t < b.t; });
  CleanGroundTruth(log.groundtruth, gt_stats);
  // Vicon rows are stamped on reception: without this the VIO velocities
  // synthesized from them have spikes of tens of m/s.
  DropJitteredGroundTruth(log.groundtruth, kMocapMinPeriodFraction, gt_stats);
  // Each two-way range is logged by both drones, so half are exact duplicates.
  CleanUwb(log.uwb, uwb_stats);
  uwb_stats.dropped[anchor_antenna.empty() ? "to/from fixed anchors (excluded)"
                                           : "to/from anchors not in the constellation"] =
      counts.anchor;
  uwb_stats.dropped["unknown tag id"] = counts.unknown_id;
  uwb_stats.dropped["between tags of one drone"] = counts.same_drone;
  uwb_stats.dropped["no range value"] = counts.non_finite;
  uwb_stats.dropped["negative range"] = counts.negative;
}

// uwb_passive.csv: compare its overheard drone–drone ranges with ours.
PassiveCheck CheckPassiveFiles(const fs::path& seq, const TagConfig& tags,
                               const std::vector<DroneId>& drones,
                               const std::vector<UwbRange>& uwb) {
  std::set<std::tuple<int, int, long long>> active;
  {
    std::map<std::pair<DroneId, int>, int> tag_of;
    for (const auto& [id, tag] : tags.tags) tag_of[{tag.drone, tag.antenna}] = id;
    for (const UwbRange& u : uwb) {
      active.emplace(tag_of[{u.from, u.from_antenna}], tag_of[{u.to, u.to_antenna}],
                     std::llround(u.t * 1e6));
    }
  }
  PassiveCheck passive;
  std::set<std::tuple<int, int, long long>> seen;
  for (DroneId id : drones) {
    CheckPassive(seq / tags.names.at(id) / "uwb_passive.csv", tags, active, passive, seen);
  }
  return passive;
}

void FillMeta(const MiluvOptions& o, const std::vector<DroneId>& drones, const TagConfig& tags,
              const VioSynthesisInfo& vio_info, const std::string& sequence, LogMeta& meta) {
  meta.drones = drones;
  for (DroneId id : drones) meta.antennas[id] = tags.arms.at(id);
  const sim::VioDriftOptions drift = DriftOptions(o.vio, vio_info.mean_path_length_m);
  meta.noise.vio_pos_drift_per_m = drift.pos_drift_m_per_sqrt_m;
  meta.noise.vio_yaw_drift_rad_per_s =
      drift.yaw_drift_deg_per_sqrt_min * M_PI / 180.0 / std::sqrt(60.0);
  Provenance& p = meta.provenance;
  p.kind = "imported";
  p.dataset = "MiLUV";
  p.sequence = sequence;
  p.seed = o.vio.seed;
  p.software_version = kVersion;
  std::string ids;
  for (DroneId id : drones)
    ids += fmt::format("{}{}={}", ids.empty() ? "" : ", ", id, tags.names.at(id));
  p.notes = fmt::format(
      "Drones {}. UWB: {} two-way ranges between drone tags (antennas = tags by increasing id, "
      "lever arms from tags.yaml); {}; uwb_passive.csv not imported. Height: "
      "height.csv (readings below 0.3 m dropped). "
      "Ground truth: mocap.csv. VIO: synthetic, seed {}, k {:.4f} m/sqrt(m), yaw {} deg/sqrt(min).",
      ids, o.raw_range ? "uncalibrated 'range_raw'" : "calibrated 'range'",
      o.anchors ? fmt::format("fixed anchors of constellation {} as node {} (antennas = anchors "
                              "by increasing id, at their anchors.yaml positions)",
                              o.anchor_constellation, kMiluvAnchorNode)
                : "fixed anchors excluded",
      o.vio.seed, drift.pos_drift_m_per_sqrt_m, drift.yaw_drift_deg_per_sqrt_min);
}

// The anchors as one node (kMiluvAnchorNode) that never moves: its frame is
// the mocap frame of anchors.yaml, its antennas the anchors. Its VIO and truth
// are that frame's identity, at the stamps of `clock`'s VIO; its height rows
// put its origin on the floor (the mocap frame's z = 0), which gives the
// estimator the anchors' height above the drones' height sensors' floor.
void AddAnchorNode(const std::map<int, Eigen::Vector3d>& anchor_pos, DroneId clock, SwarmLog& log) {
  log.meta.anchors = {kMiluvAnchorNode};
  for (const auto& [id, p] : anchor_pos) log.meta.antennas[kMiluvAnchorNode].push_back(p);
  std::vector<VioSample> fixed;
  for (const VioSample& v : log.vio) {
    if (v.drone != clock) continue;
    VioSample a;
    a.t = v.t;
    a.drone = kMiluvAnchorNode;
    fixed.push_back(a);
    log.groundtruth.push_back(GroundTruthSample{a.t, a.drone, a.p, a.q});
    log.heights.push_back(HeightSample{v.t, kMiluvAnchorNode, 0.0, kHeightStdM});
  }
  log.vio.insert(log.vio.end(), fixed.begin(), fixed.end());
  const auto by_time = [](const auto& a, const auto& b) { return a.t < b.t; };
  std::stable_sort(log.vio.begin(), log.vio.end(), by_time);
  std::stable_sort(log.groundtruth.begin(), log.groundtruth.end(), by_time);
  std::stable_sort(log.heights.begin(), log.heights.end(), by_time);
}

// Drone names (only the imported drones) and the per-stream counts.
void FillReportStreams(const std::vector<DroneId>& drones, const TagConfig& tags,
                       const SwarmLog& log, StreamStats gt_stats, StreamStats uwb_stats,
                       StreamStats height_stats, ImportReport& report) {
  report.drone_names = tags.names;
  for (auto it = report.drone_names.begin(); it != report.drone_names.end();) {
    it = std::find(drones.begin(), drones.end(), it->first) == drones.end()
             ? report.drone_names.erase(it)
             : std::next(it);
  }
  gt_stats.kept = log.groundtruth.size();
  uwb_stats.kept = log.uwb.size();
  height_stats.kept = log.heights.size();
  report.streams = {gt_stats, uwb_stats};
  if (height_stats.read > 0) report.streams.push_back(height_stats);
  StreamStats vio_stats{"vio (synthesized)"};
  vio_stats.kept = log.vio.size();
  report.streams.push_back(vio_stats);
}

// height.csv against mocap: range − (z − the drone's median z − range), the
// offset absorbing the sensor's mount; and the share reading 0.15 m short
// (obstacle tops).
std::string HeightNote(const SwarmLog& log, const TruthTrack& truth) {
  std::map<DroneId, std::vector<double>> by_drone;
  for (const HeightSample& h : log.heights) {
    if (const auto p = truth.At(h.drone, h.t)) by_drone[h.drone].push_back(p->p.z() - h.range_m);
  }
  std::vector<double> errors;
  for (auto& [d, offsets] : by_drone) {
    const double median = ComputeErrorStats(offsets).median;
    for (double o : offsets) errors.push_back(median - o);
  }
  size_t short_reads = 0;
  for (double e : errors) short_reads += e < -0.15;
  return fmt::format(
      "height.csv range − (mocap z − the drone's median offset) [m]: {}; {:.1f}% read over "
      "0.15 m short (obstacle tops, clutter); std_m = {} m",
      FormatErrorStats(ComputeErrorStats(errors)),
      errors.empty() ? 0.0 : 100.0 * short_reads / errors.size(), kHeightStdM);
}

// Measured facts: range error against truth, the std column, the passive file.
void AddNotes(const MiluvOptions& o, const SwarmLog& log, const PassiveCheck& passive,
              const VioSynthesisInfo& vio_info, ImportReport& report) {
  const TruthTrack truth(log.groundtruth, 0.1);
  std::vector<double> std_col;
  for (const UwbRange& u : log.uwb) {
    if (!std::isnan(u.std_m)) std_col.push_back(u.std_m);
  }
  std::vector<double> drone_errors, anchor_errors;
  for (const UwbRange& u : log.uwb) {
    const bool anchor = u.from == kMiluvAnchorNode || u.to == kMiluvAnchorNode;
    if (const auto e = UwbRangeError(log, truth, u))
      (anchor ? anchor_errors : drone_errors).push_back(*e);
  }
  const char* column = o.raw_range ? "range_raw" : "range";
  report.notes.push_back(fmt::format("UWB {} − true antenna distance, drone–drone [m]: {}", column,
                                     FormatErrorStats(ComputeErrorStats(drone_errors))));
  if (!anchor_errors.empty()) {
    report.notes.push_back(fmt::format(
        "UWB {} − true antenna distance, drone–anchor [m]: {}; the anchors are node {}, "
        "constellation {} of anchors.yaml ({} anchors), with a constant pose and height 0 "
        "(the mocap frame's floor) at drone {}'s VIO stamps",
        column, FormatErrorStats(ComputeErrorStats(anchor_errors)), kMiluvAnchorNode,
        o.anchor_constellation, log.meta.antennas.at(kMiluvAnchorNode).size(),
        log.meta.drones.front()));
  }
  if (!std_col.empty()) {
    report.notes.push_back(fmt::format("UWB 'std' column (used as std_m): median {:.3f} m",
                                       ComputeErrorStats(std_col).median));
  }
  report.notes.push_back(fmt::format(
      "uwb_passive.csv: {} rows; {} distinct overheard drone–drone ranges, {} of them missing "
      "from uwb_range.csv; not imported (its reception times at a third tag are a TDOA "
      "measurement the log has no row for)",
      passive.rows, passive.drone_pairs, passive.missing));
  if (!log.heights.empty()) report.notes.push_back(HeightNote(log, truth));
  report.notes.push_back(DescribeVio(o.vio, vio_info));
  const size_t outside =
      CountOutsideVio(log.uwb, log.vio, [](const UwbRange& u) { return u.from; });
  if (outside > 0) {
    report.notes.push_back(
        fmt::format("{} ranges lie outside their sender's VIO time span", outside));
  }
}

}  // namespace

ImportResult ImportMiluv(const MiluvOptions& o) {
  const fs::path seq = SequenceDir(o);
  const fs::path root = seq.parent_path();
  const fs::path tags_file =
      o.tags_file.empty() ? root / "config" / "uwb" / "tags.yaml" : o.tags_file;

  ImportResult result;
  ImportReport& report = result.report;
  report.dataset = "MiLUV";
  report.sequence = seq.filename().string();

  const TagConfig tags = ReadTags(tags_file);
  const std::set<int> anchors = ReadAnchorIds(root / "config" / "uwb" / "anchors.yaml");
  const std::vector<DroneId> drones = FindDrones(seq, tags, tags_file);

  SwarmLog& log = result.log;
  StreamStats gt_stats{"mocap.csv (ground truth)"};
  StreamStats uwb_stats{"uwb_range.csv"};
  StreamStats height_stats{"height.csv"};
  std::vector<std::string> no_height;
  std::map<int, Eigen::Vector3d> anchor_pos;
  std::map<int, int> anchor_antenna;
  if (o.anchors) {
    if (std::count(drones.begin(), drones.end(), kMiluvAnchorNode)) {
      throw std::runtime_error(
          fmt::format("MiLUV: drone {} has the anchor node's id; import it with --no-anchors",
                      kMiluvAnchorNode));
    }
    anchor_pos =
        ReadConstellation(root / "config" / "uwb" / "anchors.yaml", o.anchor_constellation);
    for (const auto& [id, p] : anchor_pos) anchor_antenna.emplace(id, anchor_antenna.size());
  }
  ReadStreams(o, seq, tags, anchors, anchor_antenna, drones, log, gt_stats, uwb_stats, height_stats,
              no_height);

  Progress(o, 0.6, "checking uwb_passive.csv");
  const PassiveCheck passive = CheckPassiveFiles(seq, tags, drones, log.uwb);

  if (o.max_duration_s > 0) CropLog(log, EarliestTime(log) + o.max_duration_s);

  Progress(o, 0.7, "synthesizing VIO");
  VioSynthesisInfo vio_info;
  log.vio = SynthesizeSwarmVio(log.groundtruth, drones, o.vio, &vio_info);

  FillMeta(o, drones, tags, vio_info, report.sequence, log.meta);
  FillReportStreams(drones, tags, log, gt_stats, uwb_stats, height_stats, report);
  if (!anchor_pos.empty()) AddAnchorNode(anchor_pos, drones.front(), log);
  AddNotes(o, log, passive, vio_info, report);
  if (!no_height.empty()) {
    report.notes.push_back(fmt::format("no height.csv for {}: no height stream of those drones",
                                       fmt::join(no_height, ", ")));
  }
  Progress(o, 1.0, "done");
  return result;
}

}  // namespace swarmfuse::importers
