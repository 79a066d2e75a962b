// YAML scenario files. Every error names the file, line, column and the
// dotted field path; unknown fields are rejected because they are usually
// typos that would otherwise be silently ignored.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "io/yaml_field.h"
#include "sim/scenario.h"

namespace swarmfuse::sim {
namespace {

using Field = io::YamlField;

enum class Range { kAny, kNonNegative, kPositive, kProbability };

double Checked(const Field& f, Range range) {
  const double v = f.Double();
  switch (range) {
    case Range::kAny:
      break;
    case Range::kNonNegative:
      if (v < 0.0) f.Fail("must be >= 0, got " + f.Text());
      break;
    case Range::kPositive:
      if (v <= 0.0) f.Fail("must be > 0, got " + f.Text());
      break;
    case Range::kProbability:
      if (v < 0.0 || v > 1.0) f.Fail("must be in [0, 1], got " + f.Text());
      break;
  }
  return v;
}

void Get(const Field& m, const std::string& key, double& out, Range range = Range::kAny) {
  if (m.Has(key)) out = Checked(m[key], range);
}
void Get(const Field& m, const std::string& key, bool& out) {
  if (m.Has(key)) out = m[key].Bool();
}
void Get(const Field& m, const std::string& key, Eigen::Vector3d& out) {
  if (m.Has(key)) out = m[key].Vec3();
}

TrajectoryLimits ParseLimits(const Field& f, TrajectoryLimits l) {
  f.ExpectMap({"max_velocity", "max_acceleration"});
  Get(f, "max_velocity", l.max_velocity, Range::kPositive);
  Get(f, "max_acceleration", l.max_acceleration, Range::kPositive);
  return l;
}

YawDynamics ParseYawDynamics(const Field& f, YawDynamics y) {
  f.ExpectMap({"time_constant_s", "max_rate_deg_s", "max_acceleration_deg_s2",
               "min_facing_distance_m", "min_speed"});
  Get(f, "time_constant_s", y.time_constant_s, Range::kPositive);
  Get(f, "max_rate_deg_s", y.max_rate_deg_s, Range::kPositive);
  Get(f, "max_acceleration_deg_s2", y.max_acceleration_deg_s2, Range::kPositive);
  Get(f, "min_facing_distance_m", y.min_facing_distance_m, Range::kNonNegative);
  Get(f, "min_speed", y.min_speed, Range::kNonNegative);
  return y;
}

YawSpec ParseYaw(const Field& f) {
  static const char* kModes = "constant, velocity, face_point, face_drone, face_centroid";
  YawSpec y;
  std::string mode;
  if (f.IsScalar()) {
    mode = f.String();
  } else {
    f.ExpectMap({"mode", "heading_deg", "point", "drone"});
    if (!f.Has("mode")) f.Fail(std::string("missing 'mode' (one of ") + kModes + ")");
    mode = f["mode"].String();
    Get(f, "heading_deg", y.heading_deg);
  }
  const Field mode_field = f.IsScalar() ? f : f["mode"];
  if (mode == "constant") {
    y.mode = YawMode::kConstant;
  } else if (mode == "velocity") {
    y.mode = YawMode::kVelocity;
  } else if (mode == "face_centroid") {
    y.mode = YawMode::kFaceCentroid;
  } else if (mode == "face_point") {
    y.mode = YawMode::kFacePoint;
    if (!f.Has("point")) f.Fail("face_point needs 'point: [x, y]'");
    const Eigen::Vector2d p = f["point"].Vec2();
    y.point = {p.x(), p.y(), 0.0};
  } else if (mode == "face_drone") {
    y.mode = YawMode::kFaceDrone;
    if (!f.Has("drone")) f.Fail("face_drone needs 'drone: <id>'");
    y.drone = static_cast<DroneId>(f["drone"].Int());
  } else {
    mode_field.Fail("unknown yaw mode '" + mode + "' (one of " + kModes + ")");
  }
  if (mode != "face_point" && f.Has("point")) f["point"].Fail("only used by mode face_point");
  if (mode != "face_drone" && f.Has("drone")) f["drone"].Fail("only used by mode face_drone");
  return y;
}

Waypoint ParseWaypoint(const Field& f, bool is_last) {
  Waypoint w;
  if (f.IsSequence()) {
    w.p = f.Vec3();
    return w;
  }
  f.ExpectMap({"p", "hover_s", "min_time_s"});
  if (!f.Has("p")) f.Fail("missing 'p: [x, y, z]'");
  w.p = f["p"].Vec3();
  Get(f, "hover_s", w.hover_s, Range::kNonNegative);
  Get(f, "min_time_s", w.min_time_s, Range::kNonNegative);
  if (w.min_time_s > 0.0 && w.hover_s <= 0.0 && !is_last) {
    f["min_time_s"].Fail("only applies to a stop (a waypoint with hover_s > 0, or the last)");
  }
  return w;
}

DronePlan ParseDrone(const Field& f) {
  f.ExpectMap({"id", "start", "start_hover_s", "yaw", "limits", "waypoints"});
  DronePlan d;
  if (!f.Has("id")) f.Fail("missing 'id'");
  const int64_t id = f["id"].Int();
  if (id < 0 || id > 1000000) f["id"].Fail("drone ids must be in [0, 1000000]");
  d.id = static_cast<DroneId>(id);
  if (!f.Has("start")) f.Fail("missing 'start: [x, y, z]'");
  d.start = f["start"].Vec3();
  Get(f, "start_hover_s", d.start_hover_s, Range::kNonNegative);
  if (f.Has("yaw")) d.yaw = ParseYaw(f["yaw"]);
  if (f.Has("limits")) d.limits = ParseLimits(f["limits"], TrajectoryLimits{});
  if (f.Has("waypoints")) {
    const Field w = f["waypoints"];
    w.ExpectSequence();
    for (size_t i = 0; i < w.size(); ++i) {
      d.waypoints.push_back(ParseWaypoint(w[i], i + 1 == w.size()));
      const Eigen::Vector3d prev = i == 0 ? d.start : d.waypoints[i - 1].p;
      if ((d.waypoints.back().p - prev).norm() < 1e-6) w[i].Fail("repeats the previous point");
    }
  }
  return d;
}

FormationStep ParseStep(const Field& f) {
  f.ExpectMap({"shape", "center", "heading_deg", "altitude_m", "spacing_m", "hover_s", "min_time_s",
               "yaw"});
  FormationStep s;
  if (!f.Has("shape")) f.Fail("missing 'shape'");
  const std::string shape = f["shape"].String();
  const auto parsed = ParseFormationShape(shape);
  if (!parsed) {
    std::string list;
    for (const std::string& n : FormationShapeNames()) list += (list.empty() ? "" : ", ") + n;
    f["shape"].Fail("unknown shape '" + shape + "' (one of " + list + ")");
  }
  s.shape = *parsed;
  if (f.Has("center")) s.center = f["center"].Vec2();
  Get(f, "heading_deg", s.heading_deg);
  if (f.Has("altitude_m")) s.altitude_m = f["altitude_m"].Double();
  if (f.Has("spacing_m")) s.spacing_m = Checked(f["spacing_m"], Range::kPositive);
  if (f.Has("hover_s")) s.hover_s = Checked(f["hover_s"], Range::kNonNegative);
  Get(f, "min_time_s", s.min_time_s, Range::kNonNegative);
  if (f.Has("yaw")) s.yaw = ParseYaw(f["yaw"]);
  return s;
}

FormationPlan ParseFormation(const Field& f) {
  f.ExpectMap({"drones", "count", "spacing_m", "altitude_m", "stagger_m", "hover_s", "assign",
               "switching", "yaw", "steps"});
  FormationPlan p;
  if (f.Has("drones") == f.Has("count")) f.Fail("give exactly one of 'drones: [ids]' or 'count'");
  if (f.Has("drones")) {
    const Field d = f["drones"];
    d.ExpectSequence();
    std::set<DroneId> seen;
    for (size_t i = 0; i < d.size(); ++i) {
      const int64_t id = d[i].Int();
      if (id < 0 || id > 1000000) d[i].Fail("drone ids must be in [0, 1000000]");
      if (!seen.insert(static_cast<DroneId>(id)).second) d[i].Fail("duplicate drone id");
      p.drones.push_back(static_cast<DroneId>(id));
    }
  } else {
    const int64_t n = f["count"].Int();
    if (n < 1 || n > 64) f["count"].Fail("must be in [1, 64]");
    for (int64_t i = 0; i < n; ++i) p.drones.push_back(static_cast<DroneId>(i));
  }
  Get(f, "spacing_m", p.spacing_m, Range::kPositive);
  Get(f, "altitude_m", p.altitude_m);
  Get(f, "stagger_m", p.stagger_m);
  Get(f, "hover_s", p.hover_s, Range::kNonNegative);
  if (f.Has("assign")) {
    const std::string a = f["assign"].String();
    if (a != "auto" && a != "fixed")
      f["assign"].Fail("expected 'auto' or 'fixed', got '" + a + "'");
    p.auto_assign = a == "auto";
  }
  if (f.Has("switching")) {
    const std::string w = f["switching"].String();
    if (w != "lockstep" && w != "sequential")
      f["switching"].Fail("expected 'lockstep' or 'sequential', got '" + w + "'");
    p.switching = w == "sequential" ? FormationPlan::Switching::kSequential
                                    : FormationPlan::Switching::kLockstep;
  }
  if (f.Has("yaw")) p.yaw = ParseYaw(f["yaw"]);
  if (!f.Has("steps")) f.Fail("missing 'steps'");
  const Field steps = f["steps"];
  steps.ExpectSequence();
  if (steps.size() == 0) steps.Fail("needs at least one step");
  for (size_t i = 0; i < steps.size(); ++i) p.steps.push_back(ParseStep(steps[i]));
  return p;
}

void ParseVio(const Field& f, VioDriftOptions& o) {
  f.ExpectMap({"rate_hz", "origin_extent_xy_m", "origin_extent_z_m", "random_yaw",
               "pos_drift_m_per_sqrt_m", "yaw_drift_deg_per_sqrt_min", "yaw_drift_deg_per_sqrt_m",
               "pos_noise_m", "vel_noise_mps"});
  Get(f, "rate_hz", o.rate_hz, Range::kNonNegative);
  Get(f, "origin_extent_xy_m", o.origin_extent_xy_m, Range::kNonNegative);
  Get(f, "origin_extent_z_m", o.origin_extent_z_m, Range::kNonNegative);
  Get(f, "random_yaw", o.random_yaw);
  Get(f, "pos_drift_m_per_sqrt_m", o.pos_drift_m_per_sqrt_m, Range::kNonNegative);
  Get(f, "yaw_drift_deg_per_sqrt_min", o.yaw_drift_deg_per_sqrt_min, Range::kNonNegative);
  Get(f, "yaw_drift_deg_per_sqrt_m", o.yaw_drift_deg_per_sqrt_m, Range::kNonNegative);
  Get(f, "pos_noise_m", o.pos_noise_m, Range::kNonNegative);
  Get(f, "vel_noise_mps", o.vel_noise_mps, Range::kNonNegative);
}

std::vector<Eigen::Vector3d> ParseAntennas(const Field& f) {
  f.ExpectSequence();
  if (f.size() == 0) f.Fail("needs at least one antenna");
  std::vector<Eigen::Vector3d> v;
  for (size_t i = 0; i < f.size(); ++i) v.push_back(f[i].Vec3());
  return v;
}

void ParseUwb(const Field& f, UwbOptions& o) {
  f.ExpectMap({"enabled", "rate_hz", "noise_std_m", "bias_min_m", "bias_max_m", "outlier_rate",
               "outlier_min_m", "outlier_max_m", "outlier_scale_m", "dropout_rate", "burst_rate_hz",
               "burst_mean_s", "max_range_m", "calibration_std_m", "simulate_power",
               "power_at_1m_dbm", "power_std_db", "antennas", "antennas_per_drone"});
  Get(f, "enabled", o.enabled);
  Get(f, "rate_hz", o.rate_hz, Range::kPositive);
  Get(f, "noise_std_m", o.noise_std_m, Range::kNonNegative);
  Get(f, "bias_min_m", o.bias_min_m);
  Get(f, "bias_max_m", o.bias_max_m);
  if (o.bias_min_m > o.bias_max_m) f.Fail("bias_min_m must be <= bias_max_m");
  Get(f, "outlier_rate", o.outlier_rate, Range::kProbability);
  Get(f, "outlier_min_m", o.outlier_min_m, Range::kNonNegative);
  Get(f, "outlier_max_m", o.outlier_max_m, Range::kNonNegative);
  if (o.outlier_min_m > o.outlier_max_m) f.Fail("outlier_min_m must be <= outlier_max_m");
  Get(f, "outlier_scale_m", o.outlier_scale_m, Range::kPositive);
  Get(f, "dropout_rate", o.dropout_rate, Range::kProbability);
  Get(f, "burst_rate_hz", o.burst_rate_hz, Range::kNonNegative);
  Get(f, "burst_mean_s", o.burst_mean_s, Range::kNonNegative);
  Get(f, "max_range_m", o.max_range_m, Range::kPositive);
  Get(f, "calibration_std_m", o.calibration_std_m, Range::kNonNegative);
  Get(f, "simulate_power", o.simulate_power);
  Get(f, "power_at_1m_dbm", o.power_at_1m_dbm);
  Get(f, "power_std_db", o.power_std_db, Range::kNonNegative);
  if (f.Has("antennas")) o.antennas = ParseAntennas(f["antennas"]);
  if (f.Has("antennas_per_drone")) {
    const Field m = f["antennas_per_drone"];
    if (!m.IsMap()) m.Fail("expected a mapping from drone id to a list of [x, y, z]");
    for (const auto& [key, value] : m.Entries()) {
      const int64_t id = key.Int();
      o.antennas_per_drone[static_cast<DroneId>(id)] = ParseAntennas(value);
    }
  }
}

// An optional string field naming one of `choices`; anything else fails
// with the names allowed.
template <typename Enum>
void GetChoice(const Field& f, const char* key,
               const std::vector<std::pair<std::string, Enum>>& choices, Enum& out) {
  if (!f.Has(key)) return;
  const std::string s = f[key].String();
  std::string names;
  for (const auto& [name, value] : choices) {
    if (s == name) {
      out = value;
      return;
    }
    names += (names.empty() ? "'" : " or '") + name + "'";
  }
  f[key].Fail("expected " + names + ", got '" + s + "'");
}

void ParseDetection(const Field& f, DetectionOptions& o) {
  f.ExpectMap({"enabled",          "rate_hz",        "fov_horizontal_deg",
               "fov_vertical_deg", "focal_px",       "min_range_m",
               "max_range_m",      "baseline_m",     "disparity_std_px",
               "bearing_std_px",   "miss_rate",      "false_positive_rate",
               "anonymous",        "source",         "drone_radius_m",
               "drone_width_m",    "drone_height_m", "camera_position_body",
               "camera_pitch_deg", "output_frame"});
  Get(f, "enabled", o.enabled);
  Get(f, "rate_hz", o.rate_hz, Range::kPositive);
  Get(f, "fov_horizontal_deg", o.fov_horizontal_deg, Range::kPositive);
  Get(f, "fov_vertical_deg", o.fov_vertical_deg, Range::kPositive);
  if (o.fov_horizontal_deg >= 180.0 || o.fov_vertical_deg >= 180.0) {
    f.Fail("fields of view must be below 180 degrees");
  }
  Get(f, "focal_px", o.focal_px, Range::kPositive);
  Get(f, "min_range_m", o.min_range_m, Range::kNonNegative);
  Get(f, "max_range_m", o.max_range_m, Range::kPositive);
  if (o.min_range_m >= o.max_range_m) f.Fail("min_range_m must be < max_range_m");
  Get(f, "baseline_m", o.baseline_m, Range::kPositive);
  Get(f, "disparity_std_px", o.disparity_std_px, Range::kNonNegative);
  Get(f, "bearing_std_px", o.bearing_std_px, Range::kNonNegative);
  Get(f, "miss_rate", o.miss_rate, Range::kProbability);
  Get(f, "false_positive_rate", o.false_positive_rate, Range::kProbability);
  Get(f, "anonymous", o.anonymous);
  GetChoice(f, "source",
            {{"model", DetectionSource::kModel}, {"frontend", DetectionSource::kFrontend}},
            o.source);
  Get(f, "drone_radius_m", o.drone_radius_m, Range::kNonNegative);
  Get(f, "drone_width_m", o.drone_width_m, Range::kPositive);
  Get(f, "drone_height_m", o.drone_height_m, Range::kPositive);
  Get(f, "camera_position_body", o.camera_position_body);
  Get(f, "camera_pitch_deg", o.camera_pitch_deg);
  GetChoice(f, "output_frame",
            {{"camera", DetectionFrame::kCamera}, {"yaw_aligned", DetectionFrame::kYawAlignedBody}},
            o.output_frame);
}

void ParseSensors(const Field& f, SensorOptions& o) {
  f.ExpectMap({"groundtruth_rate_hz", "vio", "uwb", "detection"});
  Get(f, "groundtruth_rate_hz", o.groundtruth_rate_hz, Range::kPositive);
  if (f.Has("vio")) ParseVio(f["vio"], o.vio);
  if (f.Has("uwb")) ParseUwb(f["uwb"], o.uwb);
  if (f.Has("detection")) ParseDetection(f["detection"], o.detection);
}

}  // namespace

namespace {

Scenario ParseScenarioFields(const Field& f, const std::string& filename) {
  if (!f.IsMap()) {
    throw ScenarioError(filename + ":1:1: a scenario file must be a mapping of fields");
  }
  f.ExpectMap({"name", "base", "seed", "limits", "yaw_dynamics", "final_hover_s", "min_duration_s",
               "min_separation_m", "drones", "formation", "sensors"});
  Scenario s;
  if (f.Has("base")) {
    const std::string base = f["base"].String();
    try {
      s = BuiltinScenario(base);
    } catch (const ScenarioError& e) {
      f["base"].Fail(e.what());
    }
  }
  s.name = f.Has("name") ? f["name"].String() : std::filesystem::path(filename).stem().string();
  f.Get("seed", &s.seed);
  if (f.Has("limits")) s.limits = ParseLimits(f["limits"], s.limits);
  if (f.Has("yaw_dynamics")) s.yaw_dynamics = ParseYawDynamics(f["yaw_dynamics"], s.yaw_dynamics);
  Get(f, "final_hover_s", s.final_hover_s, Range::kNonNegative);
  Get(f, "min_duration_s", s.min_duration_s, Range::kNonNegative);
  Get(f, "min_separation_m", s.min_separation_m, Range::kNonNegative);
  if (f.Has("drones") && f.Has("formation")) {
    f["formation"].Fail("give either 'drones' (waypoints) or 'formation', not both");
  }
  if (f.Has("drones")) {
    const Field d = f["drones"];
    d.ExpectSequence();
    if (d.size() == 0) d.Fail("needs at least one drone");
    s.drones.clear();
    s.formation.reset();
    std::set<DroneId> seen;
    for (size_t i = 0; i < d.size(); ++i) {
      s.drones.push_back(ParseDrone(d[i]));
      if (!seen.insert(s.drones.back().id).second) d[i]["id"].Fail("duplicate drone id");
    }
    for (size_t i = 0; i < d.size(); ++i) {
      const YawSpec& y = s.drones[i].yaw;
      if (y.mode == YawMode::kFaceDrone && (!seen.count(y.drone) || y.drone == s.drones[i].id)) {
        d[i]["yaw"].Fail("face_drone target " + std::to_string(y.drone) +
                         " is not another drone of the scenario");
      }
    }
  }
  if (f.Has("formation")) {
    s.drones.clear();
    s.formation = ParseFormation(f["formation"]);
  }
  if (f.Has("sensors")) ParseSensors(f["sensors"], s.sensors);
  if (!f.Has("drones") && !f.Has("formation") && !f.Has("base")) {
    f.Fail("missing 'drones' or 'formation' (or 'base: <built-in scenario>')");
  }
  return s;
}

}  // namespace

Scenario ParseScenarioYaml(const std::string& yaml_text, const std::string& filename) {
  try {
    return ParseScenarioFields(io::YamlDocument::Parse(yaml_text, filename).root(), filename);
  } catch (const io::YamlError& e) {
    throw ScenarioError(e.what());
  }
}

Scenario LoadScenarioFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path.string() + ": cannot open scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseScenarioYaml(ss.str(), path.string());
}

}  // namespace swarmfuse::sim
