#include "apps/run_config.h"

#include <fmt/format.h>

#include <fstream>
#include <set>
#include <sstream>

#include "eval/baselines/ground_truth_alignment.h"
#include "eval/baselines/range_ekf_estimator.h"
#include "eval/baselines/vio_only_estimator.h"
#include "io/yaml_field.h"
#include "sim/comm_model.h"

namespace swarmfuse::apps {
namespace {

// The fields of one YAML mapping, read one by one; Done() rejects every key
// that was not read (usually a typo) and keys given twice.
class Section {
 public:
  explicit Section(io::YamlField f) : f_(std::move(f)) {}

  template <typename T>
  void Get(const std::string& key, T* out) {
    keys_.push_back(key);
    f_.Get(key, out);
  }
  void GetEnum(const std::string& key, const std::function<void(const std::string&)>& set) {
    keys_.push_back(key);
    std::string s;
    if (!f_.Has(key) || !f_[key].Read(&s)) return;
    try {
      set(s);
    } catch (const std::invalid_argument& e) {
      f_[key].Fail(e.what());
    }
  }
  io::YamlField Child(const std::string& key) {
    keys_.push_back(key);
    return f_[key];
  }
  void Done() const { f_.ExpectMap(keys_); }

 private:
  io::YamlField f_;
  std::vector<std::string> keys_;
};

void ReadLoss(Section& parent, const std::string& key, LossOptions* loss) {
  Section r(parent.Child(key));
  r.GetEnum("kind", [&](const std::string& s) { loss->kind = ParseLossKind(s); });
  r.Get("scale", &loss->scale);
  r.Done();
}

void ReadEstimator(const io::YamlField& node, EstimatorOptions* o) {
  Section r(node);
  r.Get("frame_rate_hz", &o->frames.rate_hz);
  r.Get("frame_delay_s", &o->frames.delay_s);
  r.Get("max_vio_gap_s", &o->frames.max_vio_gap_s);
  r.Get("max_vio_extrapolation_s", &o->frames.max_vio_extrapolation_s);
  r.Get("max_prediction_extrapolation_s", &o->frames.max_prediction_extrapolation_s);
  double prediction_rate_hz = 0;  // dead: the prediction runs at the replay's rate
  r.Get("prediction_rate_hz", &prediction_rate_hz);
  {
    Section k(r.Child("keyframes"));
    k.Get("td0_m", &o->keyframes.td0_m);
    k.Get("td1_m", &o->keyframes.td1_m);
    k.Get("max_interval_s", &o->keyframes.max_interval_s);
    k.Get("window_size", &o->keyframes.window_size);
    k.Get("any_drone_motion", &o->keyframes.any_drone_motion);
    k.Get("use_intermediate_measurements", &o->factors.use_intermediate_measurements);
    k.Get("max_ranges_per_pair", &o->factors.max_ranges_per_pair);
    k.Get("max_detections_per_pair", &o->factors.max_detections_per_pair);
    k.Get("max_measurement_age_s", &o->factors.max_measurement_age_s);
    k.Done();
  }
  {
    Section p(r.Child("pruning"));
    p.Get("enabled", &o->pruning.enabled);
    p.Get("max_displacement_m", &o->pruning.max_displacement_m);
    p.Get("max_yaw_change_rad", &o->pruning.max_yaw_change_rad);
    p.Get("max_span_s", &o->pruning.max_span_s);
    p.Get("max_self_motion_m", &o->pruning.max_self_motion_m);
    p.GetEnum("range_policy",
              [&](const std::string& s) { o->pruning.range_policy = ParseRangePolicy(s); });
    p.Done();
  }
  {
    Section i(r.Child("init"));
    i.Get("min_motion_m", &o->init.min_motion_m);
    i.Get("min_ranges", &o->init.min_ranges);
    i.Get("min_detections", &o->init.min_detections);
    i.Get("yaw_hypotheses", &o->init.yaw_hypotheses);
    i.Get("translation_trials", &o->init.translation_trials);
    i.Get("small_yaw_assumption", &o->init.small_yaw_assumption);
    i.Get("max_normalized_cost", &o->init.max_normalized_cost);
    i.Get("ambiguity_ratio", &o->init.ambiguity_ratio);
    i.Get("reinit_normalized_cost", &o->health.reinit_normalized_cost);
    i.Get("reinit_solves", &o->health.reinit_solves);
    i.Get("retry_interval_s", &o->init.retry_interval_s);
    i.Get("distinct_position_m", &o->init.distinct_position_m);
    i.Get("distinct_yaw_rad", &o->init.distinct_yaw_rad);
    i.Get("yaw_free_below_m", &o->init.yaw_free_below_m);
    i.Get("height_sigma_m", &o->init.height_sigma_m);
    i.Get("lost_gated_fraction", &o->health.lost_gated_fraction);
    i.Get("lost_min_gated", &o->health.lost_min_gated);
    i.Get("seed", &o->init.seed);
    i.Done();
  }
  {
    Section s(r.Child("solver"));
    s.GetEnum("trust_region",
              [&](const std::string& v) { o->solver.trust_region = ParseTrustRegion(v); });
    s.Get("num_threads", &o->solver.num_threads);
    s.Get("max_iterations", &o->solver.max_iterations);
    s.Get("max_time_s", &o->solver.max_time_s);
    s.Get("function_tolerance", &o->solver.function_tolerance);
    s.Get("gradient_tolerance", &o->solver.gradient_tolerance);
    s.Get("parameter_tolerance", &o->solver.parameter_tolerance);
    s.Get("reuse_problem", &o->solver.reuse_problem);
    s.Done();
  }
  {
    Section m(r.Child("marginalization"));
    m.GetEnum("strategy", [&](const std::string& v) {
      o->marginalization.strategy = marginalization::ParseMarginalizationStrategy(v);
    });
    m.Get("eigenvalue_threshold", &o->marginalization.eigenvalue_threshold);
    m.Done();
  }
  r.GetEnum("jacobians",
            [&](const std::string& v) { o->factors.jacobians = ParseJacobianMode(v); });
  r.Get("stack_measurements", &o->factors.stack_measurements);
  r.Get("use_uwb", &o->factors.use_uwb);
  r.Get("init_uses_uwb", &o->init.uses_uwb);
  r.Get("use_detections", &o->factors.use_detections);
  r.Get("uwb_sigma_m", &o->factors.uwb_sigma_m);
  ReadLoss(r, "uwb_loss", &o->factors.uwb_loss);
  ReadLoss(r, "detection_loss", &o->factors.detection_loss);
  r.Get("uwb_gate_m", &o->factors.uwb_gate_m);
  r.Get("detection_gate_chi2", &o->factors.detection_gate_chi2);
  r.Get("detection_gate_prediction_sigma_m", &o->factors.detection_gate_prediction_sigma_m);
  r.Get("anonymous_match_gate_m", &o->association.match_gate_m);
  {
    Section v(r.Child("vio_noise"));
    v.Get("c_p", &o->factors.vio_noise.c_p);
    v.Get("c_psi", &o->factors.vio_noise.c_psi);
    v.Get("min_pos_sigma_m", &o->factors.vio_noise.min_pos_sigma_m);
    v.Get("min_yaw_sigma_rad", &o->factors.vio_noise.min_yaw_sigma_rad);
    v.Done();
  }
  r.Done();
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
  o.factors.uwb_loss = {LossKind::kNone, 1.0};
  o.factors.detection_loss = {LossKind::kNone, 1.0};
  o.factors.uwb_gate_m = 0;
  o.factors.detection_gate_chi2 = 0;
  o.init.small_yaw_assumption = true;
  o.init.translation_trials = 8;
  o.init.ambiguity_ratio = 1.0;
  o.factors.jacobians = JacobianMode::kAutoDiff;
  o.factors.stack_measurements = false;
  o.solver.reuse_problem = false;
  o.solver.max_iterations = 100;
  o.solver.max_time_s = 1.0;
  o.solver.function_tolerance = 1e-8;
  o.keyframes.max_interval_s = 0;
  o.keyframes.any_drone_motion = false;
  o.factors.use_intermediate_measurements = false;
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
    c.estimator.factors.use_uwb = false;
    c.estimator.init.uses_uwb = true;
    return c;
  }
  if (name == "no_detection") {
    c.estimator.factors.use_detections = false;
    return c;
  }
  if (name == "vio_only" || name == "ekf") {
    c.method = name;
    return c;
  }
  throw ConfigError("unknown preset '" + name +
                    "' (expected proposed, paper, no_uwb, no_detection, vio_only or ekf)");
}

const std::vector<std::string>& RunConfigFields() {
  static const std::vector<std::string> keys = {"preset", "method",  "estimator",
                                                "comm",   "threads", "prediction_hz"};
  return keys;
}

RunConfig ReadRunConfig(const io::YamlField& root, RunConfig base) {
  std::string preset;
  root.Get("preset", &preset);
  RunConfig c = base;
  if (!preset.empty()) {
    try {
      c = PresetConfig(preset);
    } catch (const ConfigError& e) {
      root["preset"].Fail(e.what());
    }
  }
  if (root.Has("method")) {
    const std::string m = root["method"].String();
    if (m != "swarmfuse" && m != "paper" && m != "vio_only" && m != "ekf") {
      root["method"].Fail("expected swarmfuse, paper, vio_only or ekf, got '" + m + "'");
    }
    c.method = m;
  }
  ReadEstimator(root["estimator"], &c.estimator);
  Section m(root["comm"]);
  m.Get("enabled", &c.use_comm_model);
  m.Get("loss_rate", &c.comm.link.loss_rate);
  m.Get("latency_ms", &c.comm.link.latency_ms);
  m.Get("jitter_ms", &c.comm.link.jitter_ms);
  m.Get("seed", &c.comm_seed);
  m.Done();
  root.Get("threads", &c.threads);
  root.Get("prediction_hz", &c.prediction_hz);
  return c;
}

RunConfig ParseRunConfig(const std::string& yaml_text, const std::string& filename,
                         RunConfig base) {
  try {
    const io::YamlDocument doc = io::YamlDocument::Parse(yaml_text, filename);
    if (doc.empty()) return base;
    const io::YamlField root = doc.root();
    root.ExpectMap(RunConfigFields());
    return ReadRunConfig(root, std::move(base));
  } catch (const io::YamlError& e) {
    throw ConfigError(e.what());
  }
}

RunConfig LoadRunConfig(const std::filesystem::path& path, RunConfig base) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string() + ": cannot open config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseRunConfig(ss.str(), path.string(), std::move(base));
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
  }
  eval::EstimatorFactory factory;
  if (config.method == "swarmfuse" || config.method == "paper") {
    EstimatorOptions base = config.estimator;
    ApplyLogMeta(log.meta, &base);
    factory = [base](DroneId self) {
      EstimatorOptions o = base;
      o.self = self;
      return std::make_unique<SwarmEstimator>(o);
    };
  } else if (config.method == "vio_only" || config.method == "ekf") {
    factory = MakeBaselineFactory(log, config);
  } else {
    throw ConfigError("unknown method '" + config.method + "'");
  }
  if (config.method == "ekf" && !log.meta.range_calibration.empty()) {
    // The EKF knows nothing of calibration: hand it corrected ranges.
    SwarmLog corrected = log;
    for (auto& r : corrected.uwb) {
      auto it = log.meta.range_calibration.find({r.from, r.to});
      if (it == log.meta.range_calibration.end())
        it = log.meta.range_calibration.find({r.to, r.from});
      if (it != log.meta.range_calibration.end()) {
        r.range_m = it->second.scale * r.range_m - it->second.bias_m;
      }
    }
    return eval::Replay(corrected, factory, ro);
  }
  return eval::Replay(log, factory, ro);
}

}  // namespace swarmfuse::apps
