#include "io/meta_yaml.h"

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <string_view>
#include <utility>

#include "io/csv_reader.h"
#include "io/log_format.h"
#include "io/yaml_field.h"

namespace swarmfuse::io {
namespace {

constexpr const char* kFile = kMetaFile;

// ---------------------------------------------------------------- writing

// Numbers go in as preformatted strings: fmt's shortest round-trip form.
std::string Num(double x) { return fmt::format("{}", x); }

void EmitVector(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq << Num(v.x()) << Num(v.y()) << Num(v.z()) << YAML::EndSeq;
}

void EmitQuaternion(YAML::Emitter& out, const Eigen::Quaterniond& q) {
  out << YAML::Flow << YAML::BeginSeq << Num(q.x()) << Num(q.y()) << Num(q.z()) << Num(q.w())
      << YAML::EndSeq;
}

void EmitIfKnown(YAML::Emitter& out, const char* key, double value) {
  if (!std::isnan(value)) out << YAML::Key << key << YAML::Value << Num(value);
}

void EmitIfSet(YAML::Emitter& out, const char* key, const std::string& value) {
  if (!value.empty()) out << YAML::Key << key << YAML::Value << YAML::DoubleQuoted << value;
}

// ---------------------------------------------------------------- reading

// Every field through the shared YAML field reader; problems go to the sink
// with the key path as the column. Unknown keys are warnings (a newer writer
// may add some); a key given twice is an error.
class MetaParser {
 public:
  std::optional<LogMeta> Parse(const YamlField& root);

 private:
  static bool IsMap(const YamlField& f) {
    return f.IsMap() || f.Error("expected a mapping of keys");
  }
  static bool Required(const YamlField& map, const char* key) {
    return map.Has(key) || map[key].Error("required key is missing");
  }
  static bool Quaternion(const YamlField& f, Eigen::Quaterniond& out);
  // A number within the plausibility limits of io/log_format.h.
  static bool Number(const YamlField& f, double* out, double max_abs = kMaxAbsPositionM) {
    return f.ReadWithin(out, max_abs, kLimitNote);
  }
  static bool OptionalNumber(const YamlField& map, const char* key, double* out,
                             double max_abs = kMaxAbsPositionM) {
    return !map.Has(key) || Number(map[key], out, max_abs);
  }
  static constexpr const char* kLimitNote =
      " (beyond the plausibility limits of docs/log-format.md: a corrupt value?)";

  void ParseDrones(const YamlField& drones, std::vector<DroneId>& out, std::set<DroneId>& ids);
  void ParseProvenance(const YamlField& f, LogMeta& meta);
  void ParseAntennas(const YamlField& f, LogMeta& meta, const std::set<DroneId>& ids);
  void ParseCalibration(const YamlField& f, LogMeta& meta, const std::set<DroneId>& ids);
  void ParseCamera(const YamlField& f, LogMeta& meta);
  void ParseNoise(const YamlField& f, LogMeta& meta);
};

bool MetaParser::Quaternion(const YamlField& f, Eigen::Quaterniond& out) {
  if (!f.IsSequence() || f.size() != 4) {
    return f.Error("expected a list of 4 numbers [qx, qy, qz, qw]");
  }
  double c[4];
  for (int i = 0; i < 4; ++i) {
    if (!Number(f[i], &c[i])) return false;
  }
  out = Eigen::Quaterniond(c[3], c[0], c[1], c[2]);
  const double norm = out.norm();
  if (std::abs(norm - 1.0) > 1e-3)
    return f.Error(fmt::format("quaternion norm is {}, expected 1", norm));
  if (std::abs(norm - 1.0) > 1e-9) out.normalize();
  return true;
}

void MetaParser::ParseDrones(const YamlField& drones, std::vector<DroneId>& out,
                             std::set<DroneId>& ids) {
  for (size_t i = 0; i < drones.size(); ++i) {
    int id = 0;
    if (!drones[i].Read(&id)) continue;
    if (id < 0) {
      drones[i].Error(fmt::format("drone ids must be >= 0, got {}", id));
    } else if (!ids.insert(id).second) {
      drones[i].Error(fmt::format("drone id {} is listed twice", id));
    } else {
      out.push_back(id);
    }
  }
}

std::optional<LogMeta> MetaParser::Parse(const YamlField& root) {
  if (!IsMap(root)) return std::nullopt;
  root.ExpectMap({"format_version", "drones", "anchors", "detection_frame", "provenance",
                  "antennas", "range_calibration", "camera", "noise"},
                 /*unknown_is_error=*/false);
  LogMeta meta;
  int v = 0;
  if (Required(root, "format_version") && root["format_version"].Read(&v) &&
      (v < 1 || v > kFormatVersion)) {
    root["format_version"].Error(fmt::format(
        "unsupported version {}; this swarmfuse reads version 1 to {}", v, kFormatVersion));
  }
  if (!Required(root, "drones")) return std::nullopt;
  const YamlField drones = root["drones"];
  if (!drones.IsSequence() || drones.size() == 0) {
    drones.Error("expected a non-empty list of drone ids");
    return std::nullopt;
  }
  std::set<DroneId> ids;
  ParseDrones(drones, meta.drones, ids);
  if (root.Has("anchors")) {
    if (root["anchors"].IsSequence()) {
      ParseDrones(root["anchors"], meta.anchors, ids);
    } else {
      root["anchors"].Error("expected a list of anchor node ids");
    }
  }
  std::string frame;
  if (root.Has("detection_frame") && root["detection_frame"].Read(&frame)) {
    if (frame == DetectionFrameName(DetectionFrame::kYawAlignedBody)) {
      meta.detection_frame = DetectionFrame::kYawAlignedBody;
    } else if (frame == DetectionFrameName(DetectionFrame::kCamera)) {
      meta.detection_frame = DetectionFrame::kCamera;
    } else {
      root["detection_frame"].Error(
          fmt::format("expected 'yaw_aligned_body' or 'camera', got '{}'", frame));
    }
  }
  if (root.Has("provenance")) ParseProvenance(root["provenance"], meta);
  if (root.Has("antennas")) ParseAntennas(root["antennas"], meta, ids);
  if (root.Has("range_calibration")) ParseCalibration(root["range_calibration"], meta, ids);
  if (root.Has("camera")) ParseCamera(root["camera"], meta);
  if (root.Has("noise")) ParseNoise(root["noise"], meta);
  if (meta.detection_frame == DetectionFrame::kCamera && !meta.camera) {
    root["detection_frame"].Error(
        "detections are in the camera frame but there is no 'camera' with extrinsics");
  }
  return meta;
}

void MetaParser::ParseProvenance(const YamlField& f, LogMeta& meta) {
  if (!IsMap(f)) return;
  f.ExpectMap({"kind", "scenario", "seed", "software_version", "dataset", "sequence", "notes"},
              false);
  Provenance& p = meta.provenance;
  f.Get("kind", &p.kind);
  f.Get("scenario", &p.scenario);
  f.Get("software_version", &p.software_version);
  f.Get("dataset", &p.dataset);
  f.Get("sequence", &p.sequence);
  f.Get("notes", &p.notes);
  if (!p.kind.empty() && p.kind != "simulated" && p.kind != "imported") {
    f["kind"].Error(fmt::format("expected 'simulated' or 'imported', got '{}'", p.kind));
  }
  f.Get("seed", &p.seed);
}

void MetaParser::ParseAntennas(const YamlField& f, LogMeta& meta, const std::set<DroneId>& ids) {
  if (!IsMap(f)) return;
  f.ExpectUniqueKeys();
  for (const auto& [key, list] : f.Entries()) {
    int id = 0;
    if (!key.Read(&id)) continue;
    if (!ids.count(id)) {
      key.Error(fmt::format("drone {} is not in 'drones'", id));
      continue;
    }
    if (!list.IsSequence() || list.size() == 0) {
      list.Error("expected a non-empty list of lever arms [[x, y, z], ...]");
      continue;
    }
    std::vector<Eigen::Vector3d> arms(list.size());
    bool ok = true;
    for (size_t i = 0; i < list.size() && ok; ++i) {
      ok = list[i].ReadWithin(&arms[i], kMaxLeverArmM, kLimitNote);
    }
    if (ok) meta.antennas[id] = std::move(arms);
  }
}

void MetaParser::ParseCalibration(const YamlField& f, LogMeta& meta, const std::set<DroneId>& ids) {
  if (!f.IsSequence()) {
    f.Error("expected a list of {from, to, bias_m, scale}");
    return;
  }
  for (size_t i = 0; i < f.size(); ++i) {
    const YamlField e = f[i];
    if (!IsMap(e)) continue;
    e.ExpectMap({"from", "to", "bias_m", "scale"}, false);
    int ends[2] = {0, 0};
    bool ok = true;
    const char* keys[2] = {"from", "to"};
    for (int k = 0; k < 2 && ok; ++k) {
      ok = Required(e, keys[k]) && e[keys[k]].Read(&ends[k]);
      if (ok && !ids.count(ends[k])) {
        ok = e[keys[k]].Error(fmt::format("drone {} is not in 'drones'", ends[k]));
      }
    }
    RangeCalibration cal;
    ok = ok && OptionalNumber(e, "bias_m", &cal.bias_m) && OptionalNumber(e, "scale", &cal.scale);
    if (ok && !(cal.scale >= kMinRangeScale && cal.scale <= kMaxRangeScale)) {
      ok = e["scale"].Error(fmt::format("scale must be in [{:g}, {:g}], got {}", kMinRangeScale,
                                        kMaxRangeScale, cal.scale));
    }
    if (!ok) continue;
    if (!meta.range_calibration.emplace(std::make_pair(ends[0], ends[1]), cal).second) {
      e.Error(fmt::format("pair ({}, {}) is calibrated twice", ends[0], ends[1]));
    }
  }
}

void MetaParser::ParseCamera(const YamlField& f, LogMeta& meta) {
  if (!IsMap(f)) return;
  f.ExpectMap({"fx", "fy", "cx", "cy", "width", "height", "p_body_camera", "q_body_camera"}, false);
  CameraModel cam;
  bool ok = true;
  for (const auto& [key, out] : {std::pair<const char*, double*>{"fx", &cam.fx},
                                 {"fy", &cam.fy},
                                 {"cx", &cam.cx},
                                 {"cy", &cam.cy}}) {
    ok = ok && Required(f, key) && Number(f[key], out, kMaxPixels);
  }
  for (const auto& [key, out] :
       {std::pair<const char*, int*>{"width", &cam.width}, {"height", &cam.height}}) {
    if (!Required(f, key) || !f[key].Read(out)) {
      ok = false;
    } else if (*out <= 0 || *out > kMaxPixels) {
      ok = f[key].Error(fmt::format("must be in [1, {:g}], got {}", kMaxPixels, *out));
    }
  }
  if (ok && (cam.fx <= 0 || cam.fy <= 0))
    ok = f[cam.fx <= 0 ? "fx" : "fy"].Error("focal length must be > 0");
  // Extrinsics default to the body frame, but a camera-frame log needs them
  // spelled out: a silent identity would shift every detection.
  const bool need_extrinsics = meta.detection_frame == DetectionFrame::kCamera;
  for (const char* key : {"p_body_camera", "q_body_camera"}) {
    if (!f.Has(key)) {
      if (need_extrinsics) {
        ok = f[key].Error("required key is missing (detections are in the camera frame)");
      }
      continue;
    }
    if (std::string_view(key) == "p_body_camera") {
      ok = f[key].ReadWithin(&cam.p_body_camera, kMaxLeverArmM, kLimitNote) && ok;
    } else {
      ok = Quaternion(f[key], cam.q_body_camera) && ok;
    }
  }
  if (ok) meta.camera = cam;
}

void MetaParser::ParseNoise(const YamlField& f, LogMeta& meta) {
  if (!IsMap(f)) return;
  f.ExpectMap({"uwb_std_m", "uwb_outlier_rate", "vio_pos_drift_per_m", "vio_yaw_drift_rad_per_s",
               "det_bearing_px", "det_depth_coeff"},
              false);
  NoiseFigures& n = meta.noise;
  const std::pair<const char*, double*> fields[] = {
      {"uwb_std_m", &n.uwb_std_m},
      {"uwb_outlier_rate", &n.uwb_outlier_rate},
      {"vio_pos_drift_per_m", &n.vio_pos_drift_per_m},
      {"vio_yaw_drift_rad_per_s", &n.vio_yaw_drift_rad_per_s},
      {"det_bearing_px", &n.det_bearing_px},
      {"det_depth_coeff", &n.det_depth_coeff},
  };
  for (const auto& [key, out] : fields) {
    double value = kUnknown;
    const double max = out == &n.uwb_outlier_rate ? 1.0 : kMaxSigmaM;
    if (!OptionalNumber(f, key, &value, max) || std::isnan(value)) continue;
    if (value < 0) {
      f[key].Error(fmt::format("must be >= 0, got {}", value));
      continue;
    }
    // Estimators use it as their range σ: 1e-300 would square to 0.
    if (out == &n.uwb_std_m && value > 0 && value < kMinSigmaM) {
      f[key].Error(fmt::format("must be 0 (unknown) or >= {:g} m, got {}", kMinSigmaM, value));
      continue;
    }
    *out = value;
  }
}

}  // namespace

std::string FormatMetaYaml(const LogMeta& meta) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format_version" << YAML::Value << kFormatVersion;
  out << YAML::Key << "drones" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (DroneId id : meta.drones) out << id;
  out << YAML::EndSeq;
  if (!meta.anchors.empty()) {
    out << YAML::Key << "anchors" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (DroneId id : meta.anchors) out << id;
    out << YAML::EndSeq;
  }
  out << YAML::Key << "detection_frame" << YAML::Value
      << std::string(DetectionFrameName(meta.detection_frame));

  const Provenance& p = meta.provenance;
  out << YAML::Key << "provenance" << YAML::Value << YAML::BeginMap;
  EmitIfSet(out, "kind", p.kind);
  EmitIfSet(out, "scenario", p.scenario);
  if (p.kind == "simulated" || p.seed != 0) out << YAML::Key << "seed" << YAML::Value << p.seed;
  EmitIfSet(out, "software_version", p.software_version);
  EmitIfSet(out, "dataset", p.dataset);
  EmitIfSet(out, "sequence", p.sequence);
  EmitIfSet(out, "notes", p.notes);
  out << YAML::EndMap;

  if (!meta.antennas.empty()) {
    out << YAML::Key << "antennas" << YAML::Value << YAML::BeginMap;
    for (const auto& [id, arms] : meta.antennas) {
      out << YAML::Key << id << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (const Eigen::Vector3d& a : arms) EmitVector(out, a);
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  if (!meta.range_calibration.empty()) {
    out << YAML::Key << "range_calibration" << YAML::Value << YAML::BeginSeq;
    for (const auto& [pair, cal] : meta.range_calibration) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "from" << YAML::Value << pair.first
          << YAML::Key << "to" << YAML::Value << pair.second << YAML::Key << "bias_m" << YAML::Value
          << Num(cal.bias_m) << YAML::Key << "scale" << YAML::Value << Num(cal.scale)
          << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  if (meta.camera) {
    const CameraModel& c = *meta.camera;
    out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "fx" << YAML::Value << Num(c.fx);
    out << YAML::Key << "fy" << YAML::Value << Num(c.fy);
    out << YAML::Key << "cx" << YAML::Value << Num(c.cx);
    out << YAML::Key << "cy" << YAML::Value << Num(c.cy);
    out << YAML::Key << "width" << YAML::Value << c.width;
    out << YAML::Key << "height" << YAML::Value << c.height;
    out << YAML::Key << "p_body_camera" << YAML::Value;
    EmitVector(out, c.p_body_camera);
    out << YAML::Key << "q_body_camera" << YAML::Value;
    EmitQuaternion(out, c.q_body_camera);
    out << YAML::EndMap;
  }
  const NoiseFigures& n = meta.noise;
  out << YAML::Key << "noise" << YAML::Value << YAML::BeginMap;
  EmitIfKnown(out, "uwb_std_m", n.uwb_std_m);
  EmitIfKnown(out, "uwb_outlier_rate", n.uwb_outlier_rate);
  EmitIfKnown(out, "vio_pos_drift_per_m", n.vio_pos_drift_per_m);
  EmitIfKnown(out, "vio_yaw_drift_rad_per_s", n.vio_yaw_drift_rad_per_s);
  EmitIfKnown(out, "det_bearing_px", n.det_bearing_px);
  EmitIfKnown(out, "det_depth_coeff", n.det_depth_coeff);
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::optional<LogMeta> ParseMetaYaml(const std::string& text, IssueSink& sink, MetaYamlInfo* info) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    // yaml-cpp marks are 0-based.
    sink.Error({kFile, e.mark.line >= 0 ? e.mark.line + 1 : 0, "",
                fmt::format("invalid YAML at column {}: {}", e.mark.column + 1, e.msg)});
    return std::nullopt;
  }
  if (!root || root.IsNull()) {
    sink.Error({kFile, 0, "", "file is empty; expected format_version and drones"});
    return std::nullopt;
  }
  try {
    if (info) info->has_detection_frame = root.IsMap() && root["detection_frame"].IsDefined();
    return MetaParser().Parse(YamlField(root, "", YamlReport::ToSink(kFile, sink)));
  } catch (const YAML::Exception& e) {
    sink.Error({kFile, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", e.msg});
    return std::nullopt;
  }
}

}  // namespace swarmfuse::io
