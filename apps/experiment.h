// Parameter sweeps for `swarmfuse experiment` (docs/experiments.md): every
// combination of scenario × seed × window size × hover pruning ×
// marginalization strategy is replayed and scored against ground truth.
//
//   ExperimentConfig config = LoadExperimentConfig("docs/experiment.example.yaml");
//   ExperimentResult result = RunExperiment(config, {}, "out/experiment");
//
// writes out/experiment/runs.csv (one row per run), summary.md (averaged over
// seeds, with the effect of pruning) and timeseries/<run_id>.csv (the
// position error over time, for notebooks/strategies.ipynb).
#ifndef SWARMFUSE_APPS_EXPERIMENT_H_
#define SWARMFUSE_APPS_EXPERIMENT_H_

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "apps/run_config.h"
#include "core/swarm_log.h"
#include "eval/metrics.h"
#include "eval/replay.h"
#include "marginalization/strategy.h"

namespace swarmfuse::apps {

// One scenario of the grid: a built-in name or a YAML file.
struct ExperimentScenario {
  std::string source;  // what SimulateScenario() gets (a name, or a resolved path)
  std::string name;    // the scenario's own name, used in tables and run ids
  bool operator==(const ExperimentScenario& o) const { return source == o.source; }
};

struct ExperimentConfig {
  std::vector<ExperimentScenario> scenarios;
  std::vector<uint64_t> seeds = {1};
  std::vector<int> windows = {50};
  std::vector<bool> pruning = {false, true};
  std::vector<marginalization::MarginalizationStrategy> strategies = {
      marginalization::MarginalizationStrategy::kDrop,
      marginalization::MarginalizationStrategy::kSchur,
      marginalization::MarginalizationStrategy::kSchurFej};
  // The estimator and link options every run starts from; the grid sets
  // keyframes.window_size, pruning.enabled and marginalization.strategy.
  RunConfig base;
  eval::EvalOptions eval;
  double timeseries_hz = 10.0;  // rate of timeseries/<run_id>.csv, per pair
};

// Parses an experiment YAML. Throws ConfigError "file:line: field 'x': ..."
// on a syntax error, an unknown field, a value of the wrong type, an empty or
// repeated axis value, or a scenario that is neither built in nor a file.
// Relative scenario paths are resolved against `base_dir` (normally the
// directory of the experiment file).
ExperimentConfig ParseExperimentConfig(const std::string& yaml_text, const std::string& filename,
                                       const std::filesystem::path& base_dir = ".");
ExperimentConfig LoadExperimentConfig(const std::filesystem::path& path);

// One run of the grid.
struct ExperimentCell {
  size_t scenario = 0;  // index into ExperimentConfig::scenarios
  uint64_t seed = 1;
  int window = 50;
  bool pruning = false;
  marginalization::MarginalizationStrategy strategy =
      marginalization::MarginalizationStrategy::kSchur;
};

// All cells, grouped by (scenario, seed) so that runs sharing a simulated log
// are adjacent: scenario, seed, window, strategy, pruning (outer to inner).
std::vector<ExperimentCell> ExpandGrid(const ExperimentConfig& config);

// A file-name-safe id, e.g. "five_drone_formation_s1_w100_schur_pruned".
std::string RunId(const ExperimentConfig& config, const ExperimentCell& cell);

// The run configuration of a cell. With `single_threaded`, the replay and
// Ceres use one thread each, so that parallel cells do not oversubscribe the
// cores (solve times depend on this).
RunConfig CellRunConfig(const ExperimentConfig& config, const ExperimentCell& cell,
                        bool single_threaded);

// One row of runs.csv.
struct RunRow {
  std::string run_id;
  std::string scenario;
  uint64_t seed = 0;
  std::string strategy;
  bool pruning = false;
  int window = 0;
  eval::ErrorStats realtime;  // the 100 Hz real-time stream
  eval::ErrorStats solve;     // solve outputs alone
  double solve_ms_median = 0, solve_ms_p95 = 0;
  size_t solves = 0;
  // Medians over all solves of all drones.
  double residuals = 0, residuals_before_pruning = 0;
  double variables = 0, variables_before_pruning = 0;
  double keyframes = 0;
  double init_time_s = -1;  // latest first initialization of any pair; −1 if one never did
  int uninitialized_pairs = 0;
  double wall_s = 0;  // replay only (not the simulation)
  int replay_threads = 0, solver_threads = 0;
};

RunRow SummarizeRun(const ExperimentConfig& config, const ExperimentCell& cell,
                    const eval::EvalReport& report, const eval::ReplayResult& result,
                    const RunConfig& run_config);

// The real-time stream's error against ground truth, subsampled per
// (observer, target) pair to `rate_hz`. t is since the start of the log.
struct ErrorSample {
  double t = 0;
  DroneId observer = 0, target = 0;
  double err_pos_m = 0, err_yaw_deg = 0;
};
std::vector<ErrorSample> RealtimeErrorSeries(const SwarmLog& log, const eval::ReplayResult& result,
                                             double rate_hz, double max_gt_gap_s = 0.1);

struct ExperimentOptions {
  int jobs = 2;  // cells run in parallel; > 1 makes every run single-threaded
  bool write_timeseries = true;
  // Fraction of the cells done, and a short status ("3/12 runs"); called
  // from worker threads.
  std::function<void(double fraction, const std::string& status)> progress;
};

struct ExperimentResult {
  std::vector<RunRow> rows;  // in ExpandGrid order
  double wall_s = 0;
  int jobs = 1;  // cells that ran at once
};

// Runs the grid and writes runs.csv, summary.md, experiment.yaml (the config
// as given, when `config_text` is not empty) and timeseries/ into `out_dir`.
// Each (scenario, seed) is simulated once, by the first cell that needs it,
// and freed when its last cell is done. Rethrows the first failure.
ExperimentResult RunExperiment(const ExperimentConfig& config, const ExperimentOptions& options,
                               const std::filesystem::path& out_dir,
                               const std::string& config_text = "");

// runs.csv: header and one line per row.
void WriteRunsCsv(const std::vector<RunRow>& rows, const std::filesystem::path& path);
void WriteTimeseriesCsv(const std::vector<ErrorSample>& samples, const std::filesystem::path& path);
// summary.md: per configuration averaged over seeds, then the pruning effect.
// parallel_jobs > 1 adds a caveat to the speed-ups: those runs shared the cores.
std::string FormatSummaryMarkdown(const std::vector<RunRow>& rows, int parallel_jobs = 1);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_EXPERIMENT_H_
