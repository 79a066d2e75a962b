#include "apps/run_config.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "eval/baselines/ground_truth_alignment.h"
#include "eval/baselines/range_ekf_estimator.h"
#include "eval/baselines/vio_only_estimator.h"
#include "sim/comm_model.h"

namespace swarmfuse::apps {
namespace {

// Reads a YAML map into fields, rejecting unknown keys (usually typos) and
// values of the wrong type, with the file and line of the offending node.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, const std::string& file)
      : node_(node), path_(std::move(path)), file_(file) {
    // An absent or empty section (`estimator:` with nothing under it) is no
    // section at all.
    if (node_ && node_.IsNull()) node_ = YAML::Node(YAML::NodeType::Undefined);
    if (node_ && !node_.IsMap()) Fail(node_, "expected a mapping");
  }
  ~MapReader() noexcept(false) {
    if (!node_ || std::uncaught_exceptions() > 0) return;
    for (const auto& kv : node_) {
      // A list or mapping as a key (`? [a]`) has no text: yaml-cpp's "bad
      // conversion" named neither file nor field (found by fuzzing).
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "<non-scalar key>";
      if (!known_.count(key)) {
        std::string list;
        for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
        Fail(kv.first, fmt::format("unknown field '{}' (known: {})", Path(key), list));
      }
    }
  }

  template <typename T>
  void Get(const std::string& key, T* out) {
    known_.insert(key);
    if (!node_) return;
    const YAML::Node v = node_[key];
    if (!v) return;
    try {
      *out = v.as<T>();
    } catch (const YAML::Exception&) {
      Fail(v,
           fmt::format("field '{}': cannot read '{}' as {}", Path(key), Scalar(v), TypeName<T>()));
    }
  }
  void GetEnum(const std::string& key, const std::function<void(const std::string&)>& set) {
    std::string s;
    known_.insert(key);
    if (!node_ || !node_[key]) return;
    Get(key, &s);
    try {
      set(s);
    } catch (const std::exception& e) {
      Fail(node_[key], fmt::format("field '{}': {}", Path(key), e.what()));
    }
  }
  YAML::Node Child(const std::string& key) {
    known_.insert(key);
    if (node_ && node_[key]) return node_[key];
    return YAML::Node(YAML::NodeType::Undefined);
  }
  std::string Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  [[noreturn]] void Fail(const YAML::Node& n, const std::string& msg) const {
    throw ConfigError(fmt::format("{}:{}: {}", file_, n.Mark().line + 1, msg));
  }
  const std::string& file() const { return file_; }

 private:
  static std::string Scalar(const YAML::Node& n) {
    return n.IsScalar() ? n.Scalar() : std::string("<non-scalar>");
  }
  template <typename T>
  static const char* TypeName() {
    if constexpr (std::is_same_v<T, bool>) return "a boolean";
    if constexpr (std::is_integral_v<T>) return "an integer";
    if constexpr (std::is_floating_point_v<T>) return "a number";
    return "a string";
  }

  YAML::Node node_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> known_;
};

void ReadLoss(MapReader& parent, const std::string& key, LossOptions* loss) {
  MapReader r(parent.Child(key), parent.Path(key), parent.file());
  r.GetEnum("kind", [&](const std::string& s) { loss->kind = ParseLossKind(s); });
  r.Get("scale", &loss->scale);
}

void ReadKeyframesSection(MapReader& r, const std::string& file, EstimatorOptions* o) {
  MapReader k(r.Child("keyframes"), "estimator.keyframes", file);
  k.Get("td0_m", &o->keyframes.td0_m);
  k.Get("td1_m", &o->keyframes.td1_m);
  k.Get("max_interval_s", &o->keyframes.max_interval_s);
  k.Get("window_size", &o->keyframes.window_size);
  k.Get("any_drone_motion", &o->keyframes.any_drone_motion);
  k.Get("use_intermediate_measurements", &o->keyframes.use_intermediate_measurements);
  k.Get("max_ranges_per_pair", &o->keyframes.max_ranges_per_pair);
  k.Get("max_detections_per_pair", &o->keyframes.max_detections_per_pair);
  k.Get("max_measurement_age_s", &o->keyframes.max_measurement_age_s);
}

void ReadPruningSection(MapReader& r, const std::string& file, EstimatorOptions* o) {
  MapReader p(r.Child("pruning"), "estimator.pruning", file);
  p.Get("enabled", &o->pruning.enabled);
  p.Get("max_displacement_m", &o->pruning.max_displacement_m);
  p.Get("max_yaw_change_rad", &o->pruning.max_yaw_change_rad);
  p.Get("max_span_s", &o->pruning.max_span_s);
  p.Get("max_self_motion_m", &o->pruning.max_self_motion_m);
  p.GetEnum("range_policy", [&](const std::string& s) {
    if (s == "drop") {
      o->pruning.range_policy = HoverPruningOptions::RangePolicy::kDrop;
    } else if (s == "merge") {
      o->pruning.range_policy = HoverPruningOptions::RangePolicy::kMerge;
    } else {
      throw std::invalid_argument("expected 'drop' or 'merge', got '" + s + "'");
    }
  });
}

void ReadInitSection(MapReader& r, const std::string& file, EstimatorOptions* o) {
  MapReader i(r.Child("init"), "estimator.init", file);
  i.Get("min_motion_m", &o->init.min_motion_m);
  i.Get("min_ranges", &o->init.min_ranges);
  i.Get("min_detections", &o->init.min_detections);
  i.Get("yaw_hypotheses", &o->init.yaw_hypotheses);
  i.Get("translation_trials", &o->init.translation_trials);
  i.Get("small_yaw_assumption", &o->init.small_yaw_assumption);
  i.Get("max_normalized_cost", &o->init.max_normalized_cost);
  i.Get("ambiguity_ratio", &o->init.ambiguity_ratio);
  i.Get("reinit_normalized_cost", &o->init.reinit_normalized_cost);
  i.Get("reinit_solves", &o->init.reinit_solves);
  i.Get("retry_interval_s", &o->init.retry_interval_s);
  i.Get("distinct_position_m", &o->init.distinct_position_m);
  i.Get("distinct_yaw_rad", &o->init.distinct_yaw_rad);
  i.Get("yaw_free_below_m", &o->init.yaw_free_below_m);
  i.Get("height_sigma_m", &o->init.height_sigma_m);
  i.Get("lost_gated_fraction", &o->init.lost_gated_fraction);
  i.Get("lost_min_gated", &o->init.lost_min_gated);
  i.Get("seed", &o->init.seed);
}

void ReadSolverSection(MapReader& r, const std::string& file, EstimatorOptions* o) {
  MapReader s(r.Child("solver"), "estimator.solver", file);
  s.GetEnum("trust_region",
            [&](const std::string& v) { o->solver.trust_region = ParseTrustRegion(v); });
  s.Get("num_threads", &o->solver.num_threads);
  s.Get("max_iterations", &o->solver.max_iterations);
  s.Get("max_time_s", &o->solver.max_time_s);
  s.Get("function_tolerance", &o->solver.function_tolerance);
  s.Get("gradient_tolerance", &o->solver.gradient_tolerance);
  s.Get("parameter_tolerance", &o->solver.parameter_tolerance);
  s.Get("reuse_problem", &o->solver.reuse_problem);
}

void ReadMarginalizationSection(MapReader& r, const std::string& file, EstimatorOptions* o) {
  MapReader m(r.Child("marginalization"), "estimator.marginalization", file);
  m.GetEnum("strategy", [&](const std::string& v) {
    o->marginalization.strategy = marginalization::ParseMarginalizationStrategy(v);
  });
  m.Get("eigenvalue_threshold", &o->marginalization.eigenvalue_threshold);
}

void ReadVioNoiseSection(MapReader& r, const std::string& file, EstimatorOptions* o) {
  MapReader v(r.Child("vio_noise"), "estimator.vio_noise", file);
  v.Get("c_p", &o->vio_noise.c_p);
  v.Get("c_psi", &o->vio_noise.c_psi);
  v.Get("min_pos_sigma_m", &o->vio_noise.min_pos_sigma_m);
  v.Get("min_yaw_sigma_rad", &o->vio_noise.min_yaw_sigma_rad);
}

void ReadEstimator(const YAML::Node& node, const std::string& file, EstimatorOptions* o) {
  MapReader r(node, "estimator", file);
  r.Get("frame_rate_hz", &o->frame_rate_hz);
  r.Get("frame_delay_s", &o->frame_delay_s);
  r.Get("max_vio_gap_s", &o->max_vio_gap_s);
  r.Get("max_vio_extrapolation_s", &o->max_vio_extrapolation_s);
  r.Get("max_prediction_extrapolation_s", &o->max_prediction_extrapolation_s);
  r.Get("prediction_rate_hz", &o->prediction_rate_hz);
  ReadKeyframesSection(r, file, o);
  ReadPruningSection(r, file, o);
  ReadInitSection(r, file, o);
  ReadSolverSection(r, file, o);
  ReadMarginalizationSection(r, file, o);
  r.GetEnum("jacobians", [&](const std::string& v) { o->jacobians = ParseJacobianMode(v); });
  r.Get("stack_measurements", &o->stack_measurements);
  r.Get("use_uwb", &o->use_uwb);
  r.Get("init_uses_uwb", &o->init_uses_uwb);
  r.Get("use_detections", &o->use_detections);
  r.Get("uwb_sigma_m", &o->uwb_sigma_m);
  ReadLoss(r, "uwb_loss", &o->uwb_loss);
  ReadLoss(r, "detection_loss", &o->detection_loss);
  r.Get("uwb_gate_m", &o->uwb_gate_m);
  r.Get("detection_gate_chi2", &o->detection_gate_chi2);
  r.Get("detection_gate_prediction_sigma_m", &o->detection_gate_prediction_sigma_m);
  r.Get("anonymous_match_gate_m", &o->anonymous_match_gate_m);
  ReadVioNoiseSection(r, file, o);
}

// The baselines get ground-truth start alignments (VIO only) or heights
// (EKF): an advantage no real system has, documented in docs/baselines.md.
eval::EstimatorFactory MakeBaselineFactory(const SwarmLog& log, const RunConfig& config) {
  const Time t0 = baselines::FirstCommonVioTime(log);
  if (config.method == "vio_only") {
    std::map<DroneId, std::map<DroneId, Pose4>> align;
    for (DroneId d : log.meta.drones) align[d] = baselines::AlignmentsFromGroundTruth(log, d, t0);
    return [align](DroneId self) -> std::unique_ptr<RelativeEstimatorInterface> {
      return std::make_unique<baselines::VioOnlyEstimator>(self, align.at(self));
    };
  }
  const auto heights = baselines::HeightOffsetsFromGroundTruth(log, t0);
  return [heights](DroneId self) -> std::unique_ptr<RelativeEstimatorInterface> {
    return std::make_unique<baselines::RangeEkfEstimator>(self, baselines::EkfOptions{}, heights);
  };
}

}  // namespace

EstimatorOptions PaperEstimatorOptions() {
  EstimatorOptions o;
  o.marginalization.strategy = marginalization::MarginalizationStrategy::kDrop;
  o.uwb_loss = {LossKind::kNone, 1.0};
  o.detection_loss = {LossKind::kNone, 1.0};
  o.uwb_gate_m = 0;
  o.detection_gate_chi2 = 0;
  o.init.small_yaw_assumption = true;
  o.init.translation_trials = 8;
  o.init.ambiguity_ratio = 1.0;
  o.jacobians = JacobianMode::kAutoDiff;
  o.stack_measurements = false;
  o.solver.reuse_problem = false;
  o.solver.max_iterations = 100;
  o.solver.max_time_s = 1.0;
  o.solver.function_tolerance = 1e-8;
  o.keyframes.max_interval_s = 0;
  o.keyframes.any_drone_motion = false;
  o.keyframes.use_intermediate_measurements = false;
  return o;
}

RunConfig PresetConfig(const std::string& name) {
  RunConfig c;
  if (name == "proposed" || name == "swarmfuse") return c;
  if (name == "paper") {
    c.method = "paper";
    c.estimator = PaperEstimatorOptions();
    return c;
  }
  if (name == "no_uwb") {
    c.estimator.use_uwb = false;
    c.estimator.init_uses_uwb = true;
    return c;
  }
  if (name == "no_detection") {
    c.estimator.use_detections = false;
    return c;
  }
  if (name == "vio_only" || name == "ekf") {
    c.method = name;
    return c;
  }
  throw ConfigError("unknown preset '" + name +
                    "' (expected proposed, paper, no_uwb, no_detection, vio_only or ekf)");
}

RunConfig ParseRunConfig(const std::string& yaml_text, const std::string& filename,
                         RunConfig base) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(
        fmt::format("{}:{}:{}: {}", filename, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  if (!root || root.IsNull()) return base;
  MapReader r(root, "", filename);
  std::string preset;
  r.Get("preset", &preset);
  RunConfig c = preset.empty() ? base : PresetConfig(preset);
  r.GetEnum("method", [&](const std::string& m) {
    if (m != "swarmfuse" && m != "paper" && m != "vio_only" && m != "ekf") {
      throw std::invalid_argument("expected swarmfuse, paper, vio_only or ekf, got '" + m + "'");
    }
    c.method = m;
  });
  ReadEstimator(r.Child("estimator"), filename, &c.estimator);
  {
    MapReader m(r.Child("comm"), "comm", filename);
    m.Get("enabled", &c.use_comm_model);
    m.Get("loss_rate", &c.comm.link.loss_rate);
    m.Get("latency_ms", &c.comm.link.latency_ms);
    m.Get("jitter_ms", &c.comm.link.jitter_ms);
    m.Get("seed", &c.comm_seed);
  }
  r.Get("threads", &c.threads);
  r.Get("prediction_hz", &c.prediction_hz);
  return c;
}

RunConfig LoadRunConfig(const std::filesystem::path& path, RunConfig base) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string() + ": cannot open config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseRunConfig(ss.str(), path.string(), std::move(base));
}

eval::EstimatorFactory MakeEstimatorFactory(const SwarmLog& log, const RunConfig& config) {
  if (config.method == "swarmfuse" || config.method == "paper") {
    EstimatorOptions base = config.estimator;
    ApplyLogMeta(log.meta, &base);
    return [base](DroneId self) -> std::unique_ptr<RelativeEstimatorInterface> {
      EstimatorOptions o = base;
      o.self = self;
      return std::make_unique<SwarmEstimator>(o);
    };
  }
  if (config.method == "vio_only" || config.method == "ekf") {
    return MakeBaselineFactory(log, config);
  }
  throw ConfigError("unknown method '" + config.method + "'");
}

bool CalibrateRangesForMethod(const RunConfig& config, SwarmLog* log) {
  if (config.method != "ekf" || log->meta.range_calibration.empty()) return false;
  // The EKF knows nothing of calibration: hand it corrected ranges.
  const auto& cal = log->meta.range_calibration;
  for (auto& r : log->uwb) {
    auto it = cal.find({r.from, r.to});
    if (it == cal.end()) it = cal.find({r.to, r.from});
    if (it != cal.end()) r.range_m = it->second.scale * r.range_m - it->second.bias_m;
  }
  return true;
}

eval::ReplayResult RunMethod(const SwarmLog& log, const RunConfig& config,
                             const std::function<void(double)>& progress) {
  eval::ReplayOptions ro;
  ro.threads = config.threads;
  ro.prediction_hz = config.prediction_hz;
  ro.progress = progress;
  std::shared_ptr<sim::CommModel> comm;
  if (config.use_comm_model) {
    comm = std::make_shared<sim::CommModel>(config.comm, config.comm_seed);
    ro.link = [comm](DroneId from, DroneId to, Time t) { return comm->Arrival(from, to, t); };
    ro.duplicate_link = [comm](DroneId from, DroneId to, Time t) {
      return comm->Duplicate(from, to, t);
    };
  }
  const eval::EstimatorFactory factory = MakeEstimatorFactory(log, config);
  if (config.method != "ekf" || log.meta.range_calibration.empty()) {
    return eval::Replay(log, factory, ro);
  }
  SwarmLog corrected = log;
  CalibrateRangesForMethod(config, &corrected);
  return eval::Replay(corrected, factory, ro);
}

}  // namespace swarmfuse::apps
