// Run configuration: which method, its options, and the link model. Loaded
// from the YAML given to `swarmfuse run --config` (docs/estimator-config.md);
// every EstimatorOptions field can be set there.
#ifndef SWARMFUSE_APPS_RUN_CONFIG_H_
#define SWARMFUSE_APPS_RUN_CONFIG_H_

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/swarm_log.h"
#include "estimator/swarm_estimator.h"
#include "eval/replay.h"
#include "io/yaml_field.h"
#include "sim/comm_model.h"

namespace swarmfuse::apps {

// Ground truth a run hands to its estimators: the one named way it can reach
// one. Each input is off unless a preset or config asks for it, and every
// results table marks the rows that used one (OracleLabel).
struct OracleInputs {
  bool start_heights = false;     // each drone's true height at the start (o_d)
  bool start_alignments = false;  // each pair's true VIO-frame alignment at the start
  // Anonymous frontend detections labelled with the drone the renderer drew
  // (SwarmLog::detection_truth), boxes of no drone dropped: perception
  // without the labelling's errors.
  bool detection_labels = false;
  bool any() const { return start_heights || start_alignments || detection_labels; }
};

// The oracle inputs' names joined by " + ", or "–" (none).
std::string OracleLabel(const OracleInputs& inputs);

// The ground truth itself, taken from a log at its first common VIO time.
struct Oracle {
  std::map<DroneId, double> start_heights;                       // o_d: VIO z + o_d
  std::map<DroneId, std::map<DroneId, Pose4>> start_alignments;  // [observer][target]
};
Oracle MakeOracle(const SwarmLog& log, const OracleInputs& inputs);
// The detection_labels oracle: each anonymous detection gets its true drone
// or is dropped. Throws ConfigError if the log has anonymous detections but
// no detection truth.
void ApplyTrueLabels(SwarmLog* log);

struct RunConfig {
  // "swarmfuse" (proposed), "paper" (the original configuration),
  // "vio_only", "ekf".
  std::string method = "swarmfuse";
  EstimatorOptions estimator;
  bool use_comm_model = true;
  sim::CommOptions comm;
  uint64_t comm_seed = 1;
  int threads = 2;
  double prediction_hz = 100.0;
  OracleInputs oracle;
};

// A config that cannot be used; what() is "file:line: field 'a.b': problem".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The original paper's configuration: drop the oldest keyframe, no robust
// loss, no gating, small-yaw initialization, autodiff residuals, and a cold
// problem rebuilt on every solve.
EstimatorOptions PaperEstimatorOptions();

// Named presets: "proposed" (defaults), "paper", "no_uwb", "no_detection".
RunConfig PresetConfig(const std::string& name);

RunConfig ParseRunConfig(const std::string& yaml_text, const std::string& filename,
                         RunConfig base = {});
// The top-level fields of a run config, and reading them from a YAML
// mapping whose other keys the caller checks (an experiment file).
const std::vector<std::string>& RunConfigFields();
RunConfig ReadRunConfig(const io::YamlField& root, RunConfig base);
RunConfig LoadRunConfig(const std::filesystem::path& path, RunConfig base = {});

// The estimator of each drone for the configured method: what `swarmfuse
// run` replays and what each `swarmfuse node` runs.
eval::EstimatorFactory MakeEstimatorFactory(const SwarmLog& log, const RunConfig& config);
// Ranges as the method consumes them: the EKF knows nothing of calibration,
// so it gets corrected ranges (returns true when `log` was changed).
bool CalibrateRangesForMethod(const RunConfig& config, SwarmLog* log);

// Replays `log` with the configured method, one estimator per drone.
// `clock_shift_s`: per drone, how far its clock runs ahead of true time (a
// clock fault): the link model sends each message at its true time and it
// arrives on the receiver's clock.
// Whether the estimators of `config` label their anonymous detections of
// `log` for the others (association.broadcast_labels): replay and nodes then
// send those labelled copies in place of the raw ones.
bool LabelledBroadcast(const RunConfig& config, const SwarmLog& log);

eval::ReplayResult RunMethod(const SwarmLog& log, const RunConfig& config,
                             const std::function<void(double)>& progress = {},
                             const std::map<DroneId, double>& clock_shift_s = {});

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_RUN_CONFIG_H_
