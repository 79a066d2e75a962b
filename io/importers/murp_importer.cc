#include "io/importers/murp_importer.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <set>
#include <stdexcept>
#include <tuple>

#include "core/version.h"
#include "io/csv_reader.h"
#include "io/importers/antenna_fit.h"
#include "io/importers/dataset_paths.h"
#include "io/importers/import_util.h"
#include "io/importers/stream_cleaning.h"
#include "io/importers/table_reader.h"
#include "io/importers/truth_check.h"
#include "io/log_format.h"

namespace swarmfuse::importers {
namespace {

namespace fs = std::filesystem;

constexpr int kAntennas = 6;
constexpr double kDeg = M_PI / 180.0;

struct PairFile {
  fs::path path;
  DroneId base, target;
};

fs::path TrialDir(const fs::path& src, int trial) {
  const std::string name = fmt::format("{:02d}", trial);
  for (const fs::path& p : {src / "parsed" / name, src / name, src}) {
    if (fs::is_directory(p) && p.filename() == name) return p;
  }
  std::string present;
  for (const fs::path& parsed : {src / "parsed", src}) {
    if (!fs::is_directory(parsed)) continue;
    for (const auto& e : fs::directory_iterator(parsed)) {
      if (e.is_directory() &&
          std::regex_match(e.path().filename().string(), std::regex("[0-9]+"))) {
        present += (present.empty() ? "" : " ") + e.path().filename().string();
      }
    }
    if (!present.empty()) break;
  }
  throw std::runtime_error(
      fmt::format("MURP: trial {} not found under {}{}", name, src.string(),
                  present.empty() ? "" : " (trials present: " + present + ")"));
}

std::vector<PairFile> FindPairFiles(const fs::path& dir) {
  static const std::regex re("([0-9]+)_base-([0-9]+)_targ-([0-9]+)_win-1_step-1\\.csv");
  std::vector<PairFile> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    int base = 0, target = 0;
    // A number too large for an id names no agent of the dataset.
    if (!std::regex_match(name, m, re) || !io::ParseInt(m[2].str(), base) ||
        !io::ParseInt(m[3].str(), target)) {
      continue;
    }
    files.push_back({e.path(), base, target});
  }
  std::sort(files.begin(), files.end(), [](const PairFile& a, const PairFile& b) {
    return std::tie(a.base, a.target) < std::tie(b.base, b.target);
  });
  if (files.empty()) {
    throw std::runtime_error("MURP: no NN_base-A_targ-B_win-1_step-1.csv files in " + dir.string());
  }
  return files;
}

struct Columns {
  int t;
  int a[6], b[6];  // x y z roll pitch yaw of base and target
  int r, r_true;
  int pair[kAntennas][kAntennas], pair_true[kAntennas][kAntennas];
};

Columns FindColumns(const TableReader& r, bool need_pairs) {
  Columns c;
  c.t = r.Require("t");
  const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (int i = 0; i < 6; ++i) {
    c.a[i] = r.Require(std::string("A_") + names[i]);
    c.b[i] = r.Require(std::string("B_") + names[i]);
  }
  c.r = r.Require("r");
  c.r_true = r.Find("r_t");
  for (int i = 0; i < kAntennas; ++i) {
    for (int j = 0; j < kAntennas; ++j) {
      const std::string name = fmt::format("{}_{}", i + 1, j + 1);
      c.pair[i][j] = need_pairs ? r.Require(name) : r.Find(name);
      c.pair_true[i][j] = need_pairs ? r.Require(name + "_t") : r.Find(name + "_t");
    }
  }
  return c;
}

GroundTruthSample Pose(const TableReader& r, const int cols[6], DroneId id, Time t) {
  GroundTruthSample s;
  s.t = t;
  s.drone = id;
  s.p = Eigen::Vector3d(r.Double(cols[0], io::kMaxAbsPositionM),
                        r.Double(cols[1], io::kMaxAbsPositionM),
                        r.Double(cols[2], io::kMaxAbsPositionM));
  s.q = Eigen::Quaterniond(MurpRotation(r.Double(cols[3]), r.Double(cols[4]), r.Double(cols[5])));
  s.q.normalize();
  return s;
}

// UwbRangeError of each range (to the centres when the log has no lever
// arms), by unordered agent pair.
std::map<std::pair<DroneId, DroneId>, std::vector<double>> RangeErrorsByPair(
    const SwarmLog& log, const TruthTrack& truth) {
  std::map<std::pair<DroneId, DroneId>, std::vector<double>> out;
  for (const UwbRange& u : log.uwb) {
    if (const auto e = UwbRangeError(log, truth, u)) {
      out[{std::min(u.from, u.to), std::max(u.from, u.to)}].push_back(*e);
    }
  }
  return out;
}

void Progress(const MurpOptions& o, double fraction, const std::string& stage) {
  if (o.progress) o.progress(fraction, stage);
}

// What the pair files hold, with the counts and by-products the report uses.
struct MurpStreams {
  explicit MurpStreams(bool per_antenna)
      : uwb_stats(per_antenna ? "I_J antenna-pair ranges" : "mean range r") {}

  StreamStats gt_stats{"A_*/B_* poses (ground truth)"};
  StreamStats uwb_stats;
  size_t reverse = 0, missing = 0, negative = 0;  // ranges dropped
  std::vector<PairDistance> fit_data;
  std::map<std::tuple<DroneId, DroneId, long long>, double> r_by_direction;  // for the note
  std::vector<double> direction_diff;
  std::vector<double> geometry_bias;  // r_t − centre distance
  std::set<DroneId> agents;
};

// Receives the ranges of one pair file: counted, then kept unless missing or
// negative.
struct RangeSink {
  const TableReader& r;
  const PairFile& file;
  bool keep_ranges;
  MurpStreams& s;
  std::vector<UwbRange>& rows;

  void Take(Time t, int from_antenna, int to_antenna, int col, double range_m) {
    ++s.uwb_stats.read;
    r.RequireRangeWithinLimit(col, range_m);  // found by fuzz_import_murp
    if (!keep_ranges) {
      ++s.reverse;
      return;
    }
    if (std::isnan(range_m)) {
      ++s.missing;
      return;
    }
    if (range_m < 0) {
      ++s.negative;
      return;
    }
    UwbRange u;
    u.t = t;
    u.from = file.base;
    u.to = file.target;
    u.from_antenna = from_antenna;
    u.to_antenna = to_antenna;
    u.range_m = range_m;
    rows.push_back(u);
  }
};

// The 36 antenna-pair ranges of a row; their true distances feed the arm fit.
void TakePairRanges(const TableReader& r, const Columns& c, Time t, const GroundTruthSample& A,
                    const GroundTruthSample& B, RangeSink& sink) {
  const Eigen::Matrix3d Ra = A.q.toRotationMatrix(), Rb = B.q.toRotationMatrix();
  for (int i = 0; i < kAntennas; ++i) {
    for (int j = 0; j < kAntennas; ++j) {
      const double d_true = r.OptionalDouble(c.pair_true[i][j], kUnknown);
      if (!std::isnan(d_true)) {
        sink.s.fit_data.push_back(
            {sink.file.base, sink.file.target, i, j, A.p, B.p, Ra, Rb, d_true});
      }
      sink.Take(t, i, j, c.pair[i][j], r.OptionalDouble(c.pair[i][j], kUnknown));
    }
  }
}

// The mean range of a row; both directions' values are kept for the note.
void TakeMeanRange(const TableReader& r, const Columns& c, Time t, RangeSink& sink) {
  const PairFile& file = sink.file;
  const double range = r.OptionalDouble(c.r, kUnknown);
  const auto key = std::make_tuple(std::min(file.base, file.target),
                                   std::max(file.base, file.target), std::llround(t * 1e3));
  if (!std::isnan(range)) {
    const auto [it, inserted] = sink.s.r_by_direction.try_emplace(key, range);
    if (!inserted) sink.s.direction_diff.push_back(range - it->second);
  }
  sink.Take(t, 0, 0, c.r, range);
}

void ReadPairFile(const MurpOptions& o, const PairFile& file, MurpStreams& s, SwarmLog& log) {
  if (file.base == file.target) {
    throw std::runtime_error("MURP: " + file.path.string() + " ranges an agent to itself");
  }
  s.agents.insert(file.base);
  s.agents.insert(file.target);
  TableReader r(file.path);
  const Columns c = FindColumns(r, o.per_antenna);
  std::vector<GroundTruthSample> gt_rows;
  std::vector<UwbRange> uwb_rows;
  RangeSink sink{r, file, o.both_directions || file.base < file.target, s, uwb_rows};
  while (r.Next()) {
    const Time t = r.Stamp(c.t);
    gt_rows.push_back(Pose(r, c.a, file.base, t));
    gt_rows.push_back(Pose(r, c.b, file.target, t));
    const GroundTruthSample& A = gt_rows[gt_rows.size() - 2];
    const GroundTruthSample& B = gt_rows.back();
    const double r_true = r.OptionalDouble(c.r_true, kUnknown);
    if (!std::isnan(r_true)) s.geometry_bias.push_back(r_true - (A.p - B.p).norm());
    if (o.per_antenna) {
      TakePairRanges(r, c, t, A, B, sink);
    } else {
      TakeMeanRange(r, c, t, sink);
    }
  }
  s.gt_stats.read += gt_rows.size();
  s.gt_stats.out_of_order += CountOutOfOrder(
      gt_rows, [](const auto& g) { return g.t; }, [](const auto& g) { return g.drone; });
  s.uwb_stats.out_of_order += CountOutOfOrder(
      uwb_rows, [](const auto& u) { return u.t; }, [](const auto& u) { return u.from; });
  log.groundtruth.insert(log.groundtruth.end(), gt_rows.begin(), gt_rows.end());
  log.uwb.insert(log.uwb.end(), uwb_rows.begin(), uwb_rows.end());
}

// Per-pair bias of the mean range from another trial's truth, and the σ left.
struct Calibration {
  std::map<std::pair<DroneId, DroneId>, RangeCalibration> by_pair;
  double std_m = 0;
};

Calibration CalibrateOnTrial(const MurpOptions& o) {
  Calibration out;
  // Per antenna, the calibration trial gives the lever arms instead (ArmsFromTrial).
  if (o.calibration_trial <= 0 || o.per_antenna) return out;
  MurpOptions c;
  c.src = o.src;
  c.trial = o.calibration_trial;
  c.vio.rate_hz = 0;
  const ImportResult cal = ImportMurp(c);
  const std::map<std::pair<DroneId, DroneId>, std::vector<double>> errors =
      RangeErrorsByPair(cal.log, TruthTrack(cal.log.groundtruth, 1.5));
  std::vector<double> left;
  for (const auto& [pair, e] : errors) {
    const ErrorStats st = ComputeErrorStats(e);
    out.by_pair[pair].bias_m = st.mean;
    for (double v : e) left.push_back(v - st.mean);
  }
  out.std_m = ComputeErrorStats(left).stddev;
  return out;
}

// Fits the antenna lever arms to the true pair distances into meta.antennas.
void FitArms(const std::vector<PairDistance>& fit_data, LogMeta& meta, ImportReport& report) {
  const ArmFit fit = FitAntennaArms(fit_data);
  meta.antennas = fit.arms;
  for (auto& [id, arms] : meta.antennas) arms.resize(kAntennas, Eigen::Vector3d::Zero());
  std::string arms_text;
  for (const auto& [id, arms] : fit.arms) {
    double radius = 0, z = 0;
    for (const Eigen::Vector3d& a : arms) {
      radius += a.head<2>().norm() / arms.size();
      z = std::max(z, std::abs(a.z()));
    }
    arms_text += fmt::format("{}agent {}: mean radius {:.4f} m, max |z| {:.4f} m",
                             arms_text.empty() ? "" : "; ", id, radius, z);
  }
  report.notes.push_back(fmt::format(
      "lever arms fitted to {} true pair distances: residual RMS {:.2e} m, max {:.2e} m, {} "
      "iterations; {}",
      fit_data.size(), fit.rms_m, fit.max_abs_m, fit.iterations, arms_text));
  if (fit.rms_m > 0.01) {
    report.notes.push_back("WARNING: the fitted lever arms do not explain the true distances");
  }
}

// The lever arms fitted on the calibration trial's true pair distances, and
// each agent pair's range bias there, so that this trial's truth calibrates
// nothing.
void ArmsFromTrial(const MurpOptions& o, LogMeta& meta, ImportReport& report) {
  MurpOptions c;
  c.src = o.src;
  c.trial = o.calibration_trial;
  c.per_antenna = true;
  c.vio.rate_hz = 0;
  ImportResult cal = ImportMurp(c);
  for (DroneId d : meta.drones) {
    if (!cal.log.meta.antennas.count(d)) {
      throw std::runtime_error(fmt::format(
          "MURP: calibration trial {:02d} has no agent {}, whose lever arms trial {:02d} needs",
          o.calibration_trial, d, o.trial));
    }
  }
  // Each agent pair's range bias, as with the mean range: the median of
  // its antenna-pair errors there (non-line-of-sight pairs reach 8 m).
  const auto errors = RangeErrorsByPair(cal.log, TruthTrack(cal.log.groundtruth, 1.5));
  meta.antennas = std::move(cal.log.meta.antennas);
  std::string biases;
  for (const auto& [pair, e] : errors) {
    meta.range_calibration[pair].bias_m = ComputeErrorStats(e).median;
    biases += fmt::format("{}{}–{} {:+.3f} m", biases.empty() ? "" : ", ", pair.first, pair.second,
                          meta.range_calibration[pair].bias_m);
  }
  report.notes.push_back(
      fmt::format("antenna-pair range bias per agent pair from trial {:02d} "
                  "(median error): {}",
                  o.calibration_trial, biases));
  for (const std::string& note : cal.report.notes) {
    if (note.rfind("lever arms fitted", 0) == 0) {
      report.notes.push_back(
          fmt::format("from calibration trial {:02d}: {}", o.calibration_trial, note));
    }
  }
}

void FillNoiseAndProvenance(const MurpOptions& o, double std_m, bool calibrated,
                            const VioSynthesisInfo& vio_info, const std::string& sequence,
                            LogMeta& meta) {
  const sim::VioDriftOptions drift = DriftOptions(o.vio, vio_info.mean_path_length_m);
  meta.noise.uwb_std_m = std_m;
  meta.noise.vio_pos_drift_per_m = drift.pos_drift_m_per_sqrt_m;
  meta.noise.vio_yaw_drift_rad_per_s = drift.yaw_drift_deg_per_sqrt_min * kDeg / std::sqrt(60.0);
  Provenance& p = meta.provenance;
  p.kind = "imported";
  p.dataset = "MURP";
  p.sequence = sequence;
  p.seed = o.vio.seed;
  p.software_version = kVersion;
  p.notes = fmt::format(
      "Agents 1=acl-beta, 2=acl-alpha, 3=acl-delta. UWB: {}, {}, std {:.3f} m, 1 Hz (1 s "
      "averages). "
      "{}Ground truth: the A_*/B_* mocap poses of all pair files (R = Rx(roll) Ry(pitch) "
      "Rz(yaw)). VIO: synthetic, seed {}, k {:.4f} m/sqrt(m), yaw {} deg/sqrt(min).",
      o.per_antenna ? "one range per antenna pair I_J, lever arms fitted to I_J_t"
                    : "mean range r over the 36 antenna pairs, antenna at the agent origin",
      o.both_directions ? "both directions" : "base < target files only", std_m,
      calibrated ? fmt::format("Per-pair range bias from trial {:02d} in range_calibration. ",
                               o.calibration_trial)
      : o.per_antenna && o.calibration_trial > 0
          ? fmt::format("Lever arms and per-pair range bias from trial {:02d}. ",
                        o.calibration_trial)
          : "",
      o.vio.seed, drift.pos_drift_m_per_sqrt_m, drift.yaw_drift_deg_per_sqrt_min);
}

void FillReportStreams(const SwarmLog& log, MurpStreams& s, ImportReport& report) {
  const std::map<DroneId, std::string> names = {
      {1, "acl-beta"}, {2, "acl-alpha"}, {3, "acl-delta"}};
  for (DroneId id : log.meta.drones) {
    report.drone_names[id] = names.count(id) ? names.at(id) : fmt::format("agent {}", id);
  }
  s.gt_stats.kept = log.groundtruth.size();
  s.uwb_stats.kept = log.uwb.size();
  StreamStats vio_stats("vio (synthesized)");
  vio_stats.kept = log.vio.size();
  report.streams = {s.gt_stats, s.uwb_stats, vio_stats};
}

std::string MeanRangeErrorsByPair(const SwarmLog& log, const TruthTrack& truth) {
  std::string text;
  for (const auto& [pair, e] : RangeErrorsByPair(log, truth)) {
    const ErrorStats st = ComputeErrorStats(e);
    text += fmt::format("{}{}–{}: mean {:+.3f} σ {:.3f}", text.empty() ? "" : "; ", pair.first,
                        pair.second, st.mean, st.stddev);
  }
  return text;
}

// The calibration and how well it corrects this trial's ranges.
void AddCalibrationNotes(const MurpOptions& o, const Calibration& cal, const SwarmLog& log,
                         const TruthTrack& truth, ImportReport& report) {
  const auto& calibration = cal.by_pair;
  std::string text;
  for (const auto& [pair, c] : calibration) {
    text += fmt::format("{}{}–{}: {:+.3f} m", text.empty() ? "" : ", ", pair.first, pair.second,
                        c.bias_m);
  }
  report.notes.push_back(fmt::format(
      "range calibration (meta.range_calibration) from trial {:02d}: bias {}; σ left there "
      "{:.3f} "
      "m{}",
      o.calibration_trial, text, cal.std_m,
      o.calibration_trial == o.trial ? " (WARNING: calibrated on this very trial: optimistic)"
                                     : ""));
  std::vector<double> corrected;
  for (const UwbRange& u : log.uwb) {
    const auto a = truth.At(u.from, u.t), b = truth.At(u.to, u.t);
    const auto c = calibration.find({std::min(u.from, u.to), std::max(u.from, u.to)});
    if (!a || !b || c == calibration.end()) continue;
    corrected.push_back(c->second.scale * u.range_m - c->second.bias_m - (a->p - b->p).norm());
  }
  report.notes.push_back("calibrated mean range − centre distance on this trial [m]: " +
                         FormatErrorStats(ComputeErrorStats(corrected)));
}

// The pairs of one agent pair and second share a common error: split each
// error into the mean over its group and the rest.
std::string PairErrorSplit(const SwarmLog& log, const TruthTrack& truth) {
  std::vector<double> common, rest;
  for (size_t i = 0; i < log.uwb.size();) {
    size_t j = i;
    std::vector<double> e;
    while (j < log.uwb.size() && log.uwb[j].t == log.uwb[i].t &&
           log.uwb[j].from == log.uwb[i].from && log.uwb[j].to == log.uwb[i].to) {
      if (const auto err = UwbRangeError(log, truth, log.uwb[j++])) e.push_back(*err);
    }
    if (!e.empty()) {
      double mean = 0;
      for (double v : e) mean += v / e.size();
      common.push_back(mean);
      for (double v : e) rest.push_back(v - mean);
    }
    i = j;
  }
  return fmt::format(
      "pair range errors, common to the pairs of one agent pair and second: σ {:.3f} m; the "
      "rest: σ {:.3f} m (the pairs are not independent measurements)",
      ComputeErrorStats(common).stddev, ComputeErrorStats(rest).stddev);
}

// Range errors against truth; the overall error note goes first.
void AddRangeNotes(const MurpOptions& o, const Calibration& cal, const MurpStreams& s,
                   const SwarmLog& log, ImportReport& report) {
  const TruthTrack truth(log.groundtruth, 1.5);
  if (!o.per_antenna) {
    report.notes.push_back("mean range r − centre distance per agent pair [m]: " +
                           MeanRangeErrorsByPair(log, truth));
  }
  if (!cal.by_pair.empty()) AddCalibrationNotes(o, cal, log, truth, report);
  report.notes.insert(report.notes.begin(),
                      fmt::format("UWB {} − true {} distance [m]: {}",
                                  o.per_antenna ? "pair range" : "mean range r",
                                  o.per_antenna ? "antenna" : "centre",
                                  FormatErrorStats(ComputeErrorStats(UwbRangeErrors(log, truth)))));
  if (o.per_antenna) report.notes.push_back(PairErrorSplit(log, truth));
  if (!s.geometry_bias.empty()) {
    report.notes.push_back(
        fmt::format("mean of the true pair distances r_t − true centre distance [m]: {}",
                    FormatErrorStats(ComputeErrorStats(s.geometry_bias))));
  }
  if (!s.direction_diff.empty()) {
    report.notes.push_back(fmt::format("mean range r, B→A − A→B at the same time [m]: {}",
                                       FormatErrorStats(ComputeErrorStats(s.direction_diff), 4)));
  }
}

}  // namespace

Eigen::Matrix3d MurpRotation(double roll_deg, double pitch_deg, double yaw_deg) {
  return (Eigen::AngleAxisd(roll_deg * kDeg, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

ImportResult ImportMurp(const MurpOptions& o) {
  if (!fs::is_directory(o.src))
    throw std::runtime_error("MURP: not a directory: " + o.src.string());
  const fs::path dir = TrialDir(WithoutTrailingSlash(o.src), o.trial);
  const std::vector<PairFile> files = FindPairFiles(dir);

  ImportResult result;
  ImportReport& report = result.report;
  report.dataset = "MURP";
  report.sequence = fmt::format("trial {:02d}", o.trial);
  SwarmLog& log = result.log;

  MurpStreams s(o.per_antenna);
  for (size_t f = 0; f < files.size(); ++f) {
    Progress(o, 0.6 * f / files.size(), "reading " + files[f].path.filename().string());
    ReadPairFile(o, files[f], s, log);
  }
  // Every file repeats both agents' poses: the copies are exact duplicates.
  CleanGroundTruth(log.groundtruth, s.gt_stats);
  const Calibration cal = CalibrateOnTrial(o);
  const double std_m = o.uwb_std_m > 0 ? o.uwb_std_m
                       : cal.std_m > 0 ? cal.std_m
                       : o.per_antenna ? kMurpPairRangeStdM
                                       : kMurpMeanRangeStdM;
  for (UwbRange& u : log.uwb) u.std_m = std_m;
  CleanUwb(log.uwb, s.uwb_stats);
  s.uwb_stats.dropped["reverse direction (same measurement as A→B)"] = s.reverse;
  s.uwb_stats.dropped["empty value"] = s.missing;
  s.uwb_stats.dropped["negative range"] = s.negative;

  LogMeta& meta = log.meta;
  meta.drones.assign(s.agents.begin(), s.agents.end());
  meta.range_calibration = cal.by_pair;
  if (o.per_antenna) {
    Progress(o, 0.65, "fitting antenna lever arms");
    if (o.calibration_trial > 0) {
      ArmsFromTrial(o, meta, report);
    } else {
      FitArms(s.fit_data, meta, report);
    }
  }

  if (o.max_duration_s > 0) CropLog(log, EarliestTime(log) + o.max_duration_s);

  Progress(o, 0.8, "synthesizing VIO");
  VioSynthesisInfo vio_info;
  log.vio = SynthesizeSwarmVio(log.groundtruth, meta.drones, o.vio, &vio_info);

  FillNoiseAndProvenance(o, std_m, !cal.by_pair.empty(), vio_info, report.sequence, meta);
  FillReportStreams(log, s, report);
  AddRangeNotes(o, cal, s, log, report);
  report.notes.push_back(DescribeVio(o.vio, vio_info));
  Progress(o, 1.0, "done");
  return result;
}

}  // namespace swarmfuse::importers
