#include "io/meta_yaml.h"

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <set>
#include <string_view>
#include <utility>

#include "io/csv_reader.h"
#include "io/log_format.h"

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

int LineOf(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 0; }

// Within two edits (insert, delete, substitute, swap) of `known`: a typo
// rather than a key from a newer writer.
bool IsNearMiss(std::string_view key, std::string_view known) {
  if (key.size() < 4 || key.size() + 2 < known.size() || known.size() + 2 < key.size()) {
    return false;
  }
  // Optimal string alignment distance, on rows of the (short) keys.
  const size_t n = key.size(), m = known.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
  for (size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      const int cost = key[i - 1] == known[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && key[i - 1] == known[j - 2] && key[i - 2] == known[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m] <= 2;
}

class MetaParser {
 public:
  explicit MetaParser(IssueSink& sink) : sink_(sink) {}

  void Error(const YAML::Node& at, const std::string& path, std::string message) {
    sink_.Error({kFile, LineOf(at), path, std::move(message)});
  }

  // Unknown keys are warnings (a newer writer may add some); a key given
  // twice is an error because yaml-cpp would silently use the first.
  void CheckKeys(const YAML::Node& map, const std::string& prefix,
                 std::initializer_list<std::string_view> known) {
    std::set<std::string> seen;
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) {
        Error(kv.first, prefix + key, "key given twice");
        continue;
      }
      if (known.size() == 0) continue;
      bool found = false;
      std::string_view near;
      for (std::string_view k : known) {
        found = found || key == k;
        if (near.empty() && IsNearMiss(key, k)) near = k;
      }
      if (found) continue;
      if (!near.empty()) {
        // A misspelt known key is an error: its value would be dropped.
        Error(kv.first, prefix + key,
              fmt::format("unknown key; did you mean '{}{}'?", prefix, near));
      } else {
        sink_.Warning({kFile, LineOf(kv.first), prefix + key, "unknown key, ignored"});
      }
    }
  }

  bool IsMap(const YAML::Node& node, const std::string& path) {
    if (node.IsMap()) return true;
    Error(node, path, "expected a mapping of keys");
    return false;
  }

  // A finite number with |out| <= max_abs (the plausibility limits of
  // io/log_format.h).
  bool Double(const YAML::Node& node, const std::string& path, double& out,
              double max_abs = kMaxAbsPositionM) {
    if (!node.IsScalar() || !ParseDouble(node.Scalar(), out) || !std::isfinite(out)) {
      Error(node, path, fmt::format("expected a finite number, got '{}'", Text(node)));
      return false;
    }
    if (!(std::abs(out) <= max_abs)) {
      Error(node, path,
            fmt::format("expected a number within ±{:g}, got '{}' (beyond the plausibility "
                        "limits of docs/log-format.md: a corrupt value?)",
                        max_abs, Text(node)));
      return false;
    }
    return true;
  }

  bool Int(const YAML::Node& node, const std::string& path, int& out) {
    if (!node.IsScalar() || !ParseInt(node.Scalar(), out)) {
      Error(node, path, fmt::format("expected an integer, got '{}'", Text(node)));
      return false;
    }
    return true;
  }

  bool String(const YAML::Node& node, const std::string& path, std::string& out) {
    if (!node.IsScalar()) {
      Error(node, path, "expected a string");
      return false;
    }
    out = node.Scalar();
    return true;
  }

  // Optional numeric key of `map`; absent leaves `out` unchanged.
  bool OptionalDouble(const YAML::Node& map, const char* key, const std::string& prefix,
                      double& out, double max_abs = kMaxAbsPositionM) {
    const YAML::Node n = map[key];
    if (!n) return true;
    return Double(n, prefix + key, out, max_abs);
  }

  bool RequiredDouble(const YAML::Node& map, const char* key, const std::string& prefix,
                      double& out, double max_abs) {
    const YAML::Node n = map[key];
    if (!n) {
      Error(map, prefix + key, "required key is missing");
      return false;
    }
    return Double(n, prefix + key, out, max_abs);
  }

  // A body-frame offset: within kMaxLeverArmM.
  bool Vector(const YAML::Node& node, const std::string& path, Eigen::Vector3d& out) {
    if (!node.IsSequence() || node.size() != 3) {
      Error(node, path, "expected a list of 3 numbers [x, y, z]");
      return false;
    }
    for (int i = 0; i < 3; ++i) {
      if (!Double(node[i], fmt::format("{}[{}]", path, i), out[i], kMaxLeverArmM)) return false;
    }
    return true;
  }

  bool Quaternion(const YAML::Node& node, const std::string& path, Eigen::Quaterniond& out) {
    if (!node.IsSequence() || node.size() != 4) {
      Error(node, path, "expected a list of 4 numbers [qx, qy, qz, qw]");
      return false;
    }
    double c[4];
    for (int i = 0; i < 4; ++i) {
      if (!Double(node[i], fmt::format("{}[{}]", path, i), c[i])) return false;
    }
    out = Eigen::Quaterniond(c[3], c[0], c[1], c[2]);
    const double norm = out.norm();
    if (std::abs(norm - 1.0) > 1e-3) {
      Error(node, path, fmt::format("quaternion norm is {}, expected 1", norm));
      return false;
    }
    if (std::abs(norm - 1.0) > 1e-9) out.normalize();
    return true;
  }

  std::optional<LogMeta> Parse(const YAML::Node& root);

 private:
  static std::string Text(const YAML::Node& node) {
    if (node.IsScalar()) return node.Scalar();
    if (node.IsSequence()) return "a list";
    if (node.IsMap()) return "a mapping";
    return "nothing";
  }

  void ParseProvenance(const YAML::Node& node, LogMeta& meta);
  void ParseAntennas(const YAML::Node& node, LogMeta& meta, const std::set<DroneId>& ids);
  void ParseCalibration(const YAML::Node& node, LogMeta& meta, const std::set<DroneId>& ids);
  void ParseCamera(const YAML::Node& node, LogMeta& meta);
  void ParseNoise(const YAML::Node& node, LogMeta& meta);

  IssueSink& sink_;
};

std::optional<LogMeta> MetaParser::Parse(const YAML::Node& root) {
  if (!root || root.IsNull()) {
    sink_.Error({kFile, 0, "", "file is empty; expected format_version and drones"});
    return std::nullopt;
  }
  if (!IsMap(root, "")) return std::nullopt;
  CheckKeys(root, "",
            {"format_version", "drones", "detection_frame", "provenance", "antennas",
             "range_calibration", "camera", "noise"});
  LogMeta meta;

  const YAML::Node version = root["format_version"];
  int v = 0;
  if (!version) {
    Error(root, "format_version", "required key is missing");
  } else if (Int(version, "format_version", v) && (v < 1 || v > kFormatVersion)) {
    Error(version, "format_version",
          fmt::format("unsupported version {}; this swarmfuse reads version 1 to {}", v,
                      kFormatVersion));
  }

  const YAML::Node drones = root["drones"];
  std::set<DroneId> ids;
  if (!drones) {
    Error(root, "drones", "required key is missing");
    return std::nullopt;
  }
  if (!drones.IsSequence() || drones.size() == 0) {
    Error(drones, "drones", "expected a non-empty list of drone ids");
    return std::nullopt;
  }
  for (size_t i = 0; i < drones.size(); ++i) {
    const std::string path = fmt::format("drones[{}]", i);
    int id = 0;
    if (!Int(drones[i], path, id)) continue;
    if (id < 0) {
      Error(drones[i], path, fmt::format("drone ids must be >= 0, got {}", id));
    } else if (!ids.insert(id).second) {
      Error(drones[i], path, fmt::format("drone id {} is listed twice", id));
    } else {
      meta.drones.push_back(id);
    }
  }

  if (const YAML::Node n = root["detection_frame"]) {
    std::string frame;
    if (String(n, "detection_frame", frame)) {
      if (frame == DetectionFrameName(DetectionFrame::kYawAlignedBody)) {
        meta.detection_frame = DetectionFrame::kYawAlignedBody;
      } else if (frame == DetectionFrameName(DetectionFrame::kCamera)) {
        meta.detection_frame = DetectionFrame::kCamera;
      } else {
        Error(n, "detection_frame",
              fmt::format("expected 'yaw_aligned_body' or 'camera', got '{}'", frame));
      }
    }
  }
  if (const YAML::Node n = root["provenance"]) ParseProvenance(n, meta);
  if (const YAML::Node n = root["antennas"]) ParseAntennas(n, meta, ids);
  if (const YAML::Node n = root["range_calibration"]) ParseCalibration(n, meta, ids);
  if (const YAML::Node n = root["camera"]) ParseCamera(n, meta);
  if (const YAML::Node n = root["noise"]) ParseNoise(n, meta);
  if (meta.detection_frame == DetectionFrame::kCamera && !meta.camera) {
    Error(root["detection_frame"], "detection_frame",
          "detections are in the camera frame but there is no 'camera' with extrinsics");
  }
  return meta;
}

void MetaParser::ParseProvenance(const YAML::Node& node, LogMeta& meta) {
  if (!IsMap(node, "provenance")) return;
  CheckKeys(node, "provenance.",
            {"kind", "scenario", "seed", "software_version", "dataset", "sequence", "notes"});
  Provenance& p = meta.provenance;
  const auto str = [&](const char* key, std::string& out) {
    if (const YAML::Node n = node[key]) String(n, std::string("provenance.") + key, out);
  };
  str("kind", p.kind);
  str("scenario", p.scenario);
  str("software_version", p.software_version);
  str("dataset", p.dataset);
  str("sequence", p.sequence);
  str("notes", p.notes);
  if (!p.kind.empty() && p.kind != "simulated" && p.kind != "imported") {
    Error(node["kind"], "provenance.kind",
          fmt::format("expected 'simulated' or 'imported', got '{}'", p.kind));
  }
  if (const YAML::Node n = node["seed"]) {
    const std::string& s = n.Scalar();
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), p.seed);
    if (!n.IsScalar() || s.empty() || ec != std::errc() || ptr != s.data() + s.size()) {
      Error(n, "provenance.seed", fmt::format("expected a non-negative integer, got '{}'", s));
    }
  }
}

void MetaParser::ParseAntennas(const YAML::Node& node, LogMeta& meta,
                               const std::set<DroneId>& ids) {
  if (!IsMap(node, "antennas")) return;
  CheckKeys(node, "antennas.", {});
  for (const auto& kv : node) {
    int id = 0;
    const std::string path = "antennas." + kv.first.Scalar();
    if (!Int(kv.first, path, id)) continue;
    if (!ids.count(id)) {
      Error(kv.first, path, fmt::format("drone {} is not in 'drones'", id));
      continue;
    }
    const YAML::Node& list = kv.second;
    if (!list.IsSequence() || list.size() == 0) {
      Error(list, path, "expected a non-empty list of lever arms [[x, y, z], ...]");
      continue;
    }
    std::vector<Eigen::Vector3d> arms(list.size());
    bool ok = true;
    for (size_t i = 0; i < list.size() && ok; ++i) {
      ok = Vector(list[i], fmt::format("{}[{}]", path, i), arms[i]);
    }
    if (ok) meta.antennas[id] = std::move(arms);
  }
}

void MetaParser::ParseCalibration(const YAML::Node& node, LogMeta& meta,
                                  const std::set<DroneId>& ids) {
  if (!node.IsSequence()) {
    Error(node, "range_calibration", "expected a list of {from, to, bias_m, scale}");
    return;
  }
  for (size_t i = 0; i < node.size(); ++i) {
    const YAML::Node& e = node[i];
    const std::string prefix = fmt::format("range_calibration[{}].", i);
    if (!IsMap(e, prefix.substr(0, prefix.size() - 1))) continue;
    CheckKeys(e, prefix, {"from", "to", "bias_m", "scale"});
    int ends[2] = {0, 0};
    bool ok = true;
    const char* keys[2] = {"from", "to"};
    for (int k = 0; k < 2 && ok; ++k) {
      const YAML::Node n = e[keys[k]];
      if (!n) {
        Error(e, prefix + keys[k], "required key is missing");
        ok = false;
      } else if (!Int(n, prefix + keys[k], ends[k])) {
        ok = false;
      } else if (!ids.count(ends[k])) {
        Error(n, prefix + keys[k], fmt::format("drone {} is not in 'drones'", ends[k]));
        ok = false;
      }
    }
    RangeCalibration cal;
    ok = ok && OptionalDouble(e, "bias_m", prefix, cal.bias_m) &&
         OptionalDouble(e, "scale", prefix, cal.scale);
    if (ok && !(cal.scale >= kMinRangeScale && cal.scale <= kMaxRangeScale)) {
      Error(e["scale"], prefix + "scale",
            fmt::format("scale must be in [{:g}, {:g}], got {}", kMinRangeScale, kMaxRangeScale,
                        cal.scale));
      ok = false;
    }
    if (!ok) continue;
    if (!meta.range_calibration.emplace(std::make_pair(ends[0], ends[1]), cal).second) {
      Error(e, prefix.substr(0, prefix.size() - 1),
            fmt::format("pair ({}, {}) is calibrated twice", ends[0], ends[1]));
    }
  }
}

void MetaParser::ParseCamera(const YAML::Node& node, LogMeta& meta) {
  if (!IsMap(node, "camera")) return;
  CheckKeys(node, "camera.",
            {"fx", "fy", "cx", "cy", "width", "height", "p_body_camera", "q_body_camera"});
  CameraModel cam;
  bool ok = RequiredDouble(node, "fx", "camera.", cam.fx, kMaxPixels) &&
            RequiredDouble(node, "fy", "camera.", cam.fy, kMaxPixels) &&
            RequiredDouble(node, "cx", "camera.", cam.cx, kMaxPixels) &&
            RequiredDouble(node, "cy", "camera.", cam.cy, kMaxPixels);
  for (const char* key : {"width", "height"}) {
    const YAML::Node n = node[key];
    int& out = std::string_view(key) == "width" ? cam.width : cam.height;
    if (!n) {
      Error(node, std::string("camera.") + key, "required key is missing");
      ok = false;
    } else if (!Int(n, std::string("camera.") + key, out)) {
      ok = false;
    } else if (out <= 0 || out > kMaxPixels) {
      Error(n, std::string("camera.") + key,
            fmt::format("must be in [1, {:g}], got {}", kMaxPixels, out));
      ok = false;
    }
  }
  if (ok && (cam.fx <= 0 || cam.fy <= 0)) {
    Error(node[cam.fx <= 0 ? "fx" : "fy"], cam.fx <= 0 ? "camera.fx" : "camera.fy",
          "focal length must be > 0");
    ok = false;
  }
  // Extrinsics default to the body frame, but a camera-frame log needs them
  // spelled out: a silent identity would shift every detection.
  const bool need_extrinsics = meta.detection_frame == DetectionFrame::kCamera;
  for (const char* key : {"p_body_camera", "q_body_camera"}) {
    const YAML::Node n = node[key];
    const std::string path = std::string("camera.") + key;
    if (!n) {
      if (need_extrinsics) {
        Error(node, path, "required key is missing (detections are in the camera frame)");
        ok = false;
      }
      continue;
    }
    if (std::string_view(key) == "p_body_camera") {
      ok = Vector(n, path, cam.p_body_camera) && ok;
    } else {
      ok = Quaternion(n, path, cam.q_body_camera) && ok;
    }
  }
  if (ok) meta.camera = cam;
}

void MetaParser::ParseNoise(const YAML::Node& node, LogMeta& meta) {
  if (!IsMap(node, "noise")) return;
  CheckKeys(node, "noise.",
            {"uwb_std_m", "uwb_outlier_rate", "vio_pos_drift_per_m", "vio_yaw_drift_rad_per_s",
             "det_bearing_px", "det_depth_coeff"});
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
    if (!OptionalDouble(node, key, "noise.", value, max) || std::isnan(value)) continue;
    if (value < 0) {
      Error(node[key], std::string("noise.") + key, fmt::format("must be >= 0, got {}", value));
      continue;
    }
    // Estimators use it as their range σ: 1e-300 would square to 0.
    if (out == &n.uwb_std_m && value > 0 && value < kMinSigmaM) {
      Error(node[key], "noise.uwb_std_m",
            fmt::format("must be 0 (unknown) or >= {:g} m, got {}", kMinSigmaM, value));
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
  try {
    if (info) info->has_detection_frame = root.IsMap() && root["detection_frame"].IsDefined();
    return MetaParser(sink).Parse(root);
  } catch (const YAML::Exception& e) {
    sink.Error({kFile, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", e.msg});
    return std::nullopt;
  }
}

}  // namespace swarmfuse::io
