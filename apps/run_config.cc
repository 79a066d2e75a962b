#include "apps/run_config.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "apps/options_table.h"
#include "eval/baselines/ground_truth_alignment.h"
#include "eval/baselines/range_ekf_estimator.h"
#include "eval/baselines/vio_only_estimator.h"
#include "eval/labels.h"
#include "io/log_format.h"
#include "io/yaml_field.h"
#include "sim/comm_model.h"

namespace swarmfuse::apps {
namespace {

// The baselines take ground truth (docs/baselines.md), only through the
// oracle: start alignments (VIO only) or heights (EKF).
eval::EstimatorFactory MakeBaselineFactory(const RunConfig& config, const Oracle& oracle) {
  if (config.method == "vio_only") {
    if (!config.oracle.start_alignments) {
      throw ConfigError("method vio_only needs the oracle input oracle.start_alignments");
    }
    return [align = oracle.start_alignments](
               DroneId self) -> std::unique_ptr<RelativeEstimatorInterface> {
      return std::make_unique<baselines::VioOnlyEstimator>(self, align.at(self));
    };
  }
  return [heights =
              oracle.start_heights](DroneId self) -> std::unique_ptr<RelativeEstimatorInterface> {
    return std::make_unique<baselines::RangeEkfEstimator>(self, baselines::EkfOptions{}, heights);
  };
}

}  // namespace

std::string OracleLabel(const OracleInputs& inputs) {
  std::string out;
  if (inputs.start_heights) out = "start heights";
  if (inputs.start_alignments) out += std::string(out.empty() ? "" : " + ") + "start alignments";
  if (inputs.detection_labels) out += std::string(out.empty() ? "" : " + ") + "detection labels";
  return out.empty() ? "–" : out;
}

void ApplyTrueLabels(SwarmLog* log) {
  const eval::DetectionTruthIndex drawn(log->detection_truth);
  std::vector<Detection> labelled;
  for (Detection& d : log->detections) {
    if (d.target != kAnonymousDrone) {
      labelled.push_back(std::move(d));
      continue;
    }
    const std::optional<DroneId> drone = drawn.Drawn(d.t, d.observer, d.track_id);
    if (!drone) {
      throw ConfigError(fmt::format(
          "oracle.detection_labels: the detection of drone {} at t = {} (track {}) has no row "
          "in {}; only logs simulated with the frontend carry it",
          d.observer, d.t, d.track_id, io::kDetectionTruthFile));
    }
    if (*drone == kAnonymousDrone) continue;
    d.target = *drone;
    labelled.push_back(std::move(d));
  }
  log->detections = std::move(labelled);
}

Oracle MakeOracle(const SwarmLog& log, const OracleInputs& inputs) {
  Oracle o;
  if (!inputs.any()) return o;
  const Time t0 = baselines::FirstCommonVioTime(log);
  if (inputs.start_heights) o.start_heights = baselines::HeightOffsetsFromGroundTruth(log, t0);
  if (inputs.start_alignments) {
    for (DroneId d : log.meta.drones) {
      o.start_alignments[d] = baselines::AlignmentsFromGroundTruth(log, d, t0);
    }
  }
  return o;
}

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
  o.factors.uwb_loss_long_only = false;
  o.solver.reuse_problem = false;
  o.solver.max_iterations = 100;
  o.solver.function_tolerance = 1e-8;
  o.solver.early_stop_decrease = 0;  // Ceres' own stopping rules, as the original
  o.solver.jacobi_scaling = true;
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
    c.oracle.start_alignments = name == "vio_only";
    c.oracle.start_heights = name == "ekf";
    return c;
  }
  throw ConfigError("unknown preset '" + name +
                    "' (expected proposed, paper, no_uwb, no_detection, vio_only or ekf)");
}

const std::vector<std::string>& RunConfigFields() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = {"preset"};
    for (const std::string& key : OptionTopLevelKeys()) k.push_back(key);
    return k;
  }();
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
  ReadOptions(root, &c);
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

eval::EstimatorFactory MakeEstimatorFactory(const SwarmLog& log, const RunConfig& config) {
  // The only place ground truth is taken for an estimator.
  const Oracle oracle = MakeOracle(log, config.oracle);
  if (config.method == "swarmfuse" || config.method == "paper") {
    EstimatorOptions base = config.estimator;
    ApplyLogMeta(log.meta, &base);
    if (config.oracle.start_heights) base.init.height_offsets = oracle.start_heights;
    if (config.oracle.start_alignments) {
      throw ConfigError("method " + config.method + " takes no oracle start alignments");
    }
    return [base](DroneId self) -> std::unique_ptr<RelativeEstimatorInterface> {
      EstimatorOptions o = base;
      o.self = self;
      return std::make_unique<SwarmEstimator>(o);
    };
  }
  if (config.method == "vio_only" || config.method == "ekf") {
    return MakeBaselineFactory(config, oracle);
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

bool LabelledBroadcast(const RunConfig& config, const SwarmLog& log) {
  // Only our estimators label; a log without anonymous detections needs no
  // lockstep.
  const bool ours = config.method == "swarmfuse" || config.method == "paper";
  return ours && config.estimator.association.broadcast_labels &&
         std::any_of(log.detections.begin(), log.detections.end(),
                     [](const Detection& d) { return d.target == kAnonymousDrone; });
}

eval::ReplayResult RunMethod(const SwarmLog& log, const RunConfig& config,
                             const std::function<void(double)>& progress,
                             const std::map<DroneId, double>& clock_shift_s) {
  eval::ReplayOptions ro;
  ro.threads = config.threads;
  ro.prediction_hz = config.prediction_hz;
  ro.progress = progress;
  std::shared_ptr<sim::CommModel> comm;
  if (config.use_comm_model) {
    comm = std::make_shared<sim::CommModel>(config.comm, config.comm_seed);
    ro.link = [comm, clock_shift_s](DroneId from, DroneId to, Time t) {
      auto ahead = [&](DroneId d) {
        const auto it = clock_shift_s.find(d);
        return it == clock_shift_s.end() ? 0.0 : it->second;
      };
      // Sent at its true time (stamped ahead of it by the sender's clock),
      // received on the receiver's clock: its estimator's time.
      const auto at = comm->Arrival(from, to, t - ahead(from));
      return at ? std::optional<Time>(*at + ahead(to)) : std::nullopt;
    };
    ro.duplicate_link = [comm](DroneId from, DroneId to, Time t) {
      return comm->Duplicate(from, to, t);
    };
  }
  const eval::EstimatorFactory factory = MakeEstimatorFactory(log, config);
  const bool calibrate = config.method == "ekf" && !log.meta.range_calibration.empty();
  if (!calibrate && !config.oracle.detection_labels) {
    ro.labelled_broadcast = LabelledBroadcast(config, log);
    return eval::Replay(log, factory, ro);
  }
  SwarmLog changed = log;
  CalibrateRangesForMethod(config, &changed);
  if (config.oracle.detection_labels) ApplyTrueLabels(&changed);
  ro.labelled_broadcast = LabelledBroadcast(config, changed);
  return eval::Replay(changed, factory, ro);
}

}  // namespace swarmfuse::apps
