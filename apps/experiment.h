// Parameter sweeps for `swarmfuse experiment` (docs/experiments.md): every
// combination of scenario × seed × window size × hover pruning ×
// marginalization strategy × fault (docs/robustness.md) is replayed and
// scored against ground truth.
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
#include <limits>
#include <string>
#include <vector>

#include "apps/fault_config.h"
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
  std::vector<DroneId> drones;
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
  // "clean" first, then the `faults:` entries; each runs on the clean run's
  // log and link seed.
  std::vector<ExperimentFault> faults = {{"clean", {}}};
  // A pair is tracked again once its error stays below this for 1 s.
  double recovery_threshold_m = 0.1;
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
  size_t fault = 0;  // index into ExperimentConfig::faults; 0 = clean
};

// All cells, grouped by (scenario, seed) so that runs sharing a simulated log
// are adjacent: scenario, seed, window, strategy, pruning, fault (outer to
// inner).
std::vector<ExperimentCell> ExpandGrid(const ExperimentConfig& config);

// A file-name-safe id, e.g. "five_drone_formation_s1_w100_schur_pruned", with
// "_<fault name>" for a fault.
std::string RunId(const ExperimentConfig& config, const ExperimentCell& cell);

// The run configuration of a cell, its fault's network part included. With
// `single_threaded`, the replay and Ceres use one thread each, so that
// parallel cells do not oversubscribe the cores (solve times depend on this).
RunConfig CellRunConfig(const ExperimentConfig& config, const ExperimentCell& cell,
                        bool single_threaded);

// One observer→target pair of a run (pairs.csv).
struct PairRow {
  DroneId observer = 0, target = 0;
  size_t n = 0;  // real-time estimates scored
  double rmse_pos_m = 0, rmse_yaw_deg = 0;
  double scored_fraction = 0;
};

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
  // Faults (docs/robustness.md).
  std::string fault = "clean";
  std::string status = "ok";       // or "error: <what the run threw>"
  size_t nonfinite_estimates = 0;  // estimates with a NaN or inf
  double scored_fraction = 0;      // mean over pairs (eval)
  int fault_drone = -1;            // the drone a fault acts on (lost, VIO fault); −1: none
  // RMSE over the pairs without the fault's drone; NaN for faults without one.
  double rmse_pos_m_unaffected = std::numeric_limits<double>::quiet_NaN();
  // After a drone comes back or its VIO jumps: the time until every pair
  // with it stays below recovery_threshold_m for 1 s; −1 if one never does;
  // NaN when the fault has no such event.
  double recovery_s = std::numeric_limits<double>::quiet_NaN();
  // Health events of all estimators: VIO jumps repaired, streams reported
  // silent, clock warnings.
  int vio_jumps = 0, silent_reports = 0, clock_warnings = 0;
  std::vector<PairRow> pairs;  // pairs.csv, for the fault table
  // A failure for the fault table: it threw, emitted a non-finite estimate,
  // or scored nothing.
  bool Failed() const { return status != "ok" || nonfinite_estimates > 0 || realtime.n == 0; }
};

// `log` is the clean log (the faults were applied to a copy for the replay;
// the ground truth is the same).
RunRow SummarizeRun(const ExperimentConfig& config, const ExperimentCell& cell,
                    const eval::EvalReport& report, const eval::ReplayResult& result,
                    const RunConfig& run_config, const SwarmLog& log);

// The RMSE of the real-time stream pooled over the pairs without `drone`
// (NaN when none was scored).
double PooledRmseWithout(const std::vector<PairRow>& pairs, DroneId drone);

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
  // Keep the finished runs of an earlier, interrupted experiment in the same
  // directory (runs.csv, pairs.csv) and run only the others. The config must
  // be the one saved in experiment.yaml.
  bool resume = false;
  // Fraction of the cells done, and a short status ("3/12 runs"); called
  // from worker threads.
  std::function<void(double fraction, const std::string& status)> progress;
};

struct ExperimentResult {
  std::vector<RunRow> rows;  // in ExpandGrid order
  double wall_s = 0;
  int jobs = 1;        // cells that ran at once
  size_t resumed = 0;  // rows kept from the earlier experiment
  size_t errors = 0;   // runs that threw (their row says why)
};

// Runs the grid and writes runs.csv, pairs.csv, summary.md, experiment.yaml
// (the config as given, when `config_text` is not empty) and timeseries/ into
// `out_dir`, every file atomically. Each (scenario, seed) is simulated once,
// by the first cell that needs it, and freed when its last cell is done. A
// run that throws is recorded (status "error: ...") and the others go on.
// Throws ConfigError for --resume with a different config.
ExperimentResult RunExperiment(const ExperimentConfig& config, const ExperimentOptions& options,
                               const std::filesystem::path& out_dir,
                               const std::string& config_text = "");

// runs.csv: header and one line per row; pairs.csv: one line per pair of
// every row. Read back (for --resume) with the same columns; throws
// io::LogError with file, line and column.
void WriteRunsCsv(const std::vector<RunRow>& rows, const std::filesystem::path& path);
void WritePairsCsv(const std::vector<RunRow>& rows, const std::filesystem::path& path);
std::vector<RunRow> ReadRunsCsv(const std::filesystem::path& runs,
                                const std::filesystem::path& pairs);
void WriteTimeseriesCsv(const std::vector<ErrorSample>& samples, const std::filesystem::path& path);
// summary.md: per configuration averaged over seeds, then the pruning effect,
// then (with faults) the fault table. parallel_jobs > 1 adds a caveat to the
// speed-ups: those runs shared the cores.
std::string FormatSummaryMarkdown(const std::vector<RunRow>& rows, int parallel_jobs = 1);
// The fault table alone: per fault, the RMSE ratio to the clean run of the
// same seed and configuration, recovery times and failure counts. Empty
// when there are no fault runs.
std::string FormatFaultTable(const std::vector<RunRow>& rows);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_EXPERIMENT_H_
