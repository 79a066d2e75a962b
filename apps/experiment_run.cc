// Running the grid of `swarmfuse experiment`: each cell replayed (with its
// faults), scored, and written; --resume keeps the runs already done.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <tuple>

#include "apps/experiment.h"
#include "apps/frontend_detections.h"
#include "eval/statistics.h"
#include "io/atomic_file.h"
#include "io/csv_reader.h"
#include "sim/faults.h"
#include "sim/simulator.h"

namespace swarmfuse::apps {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Empty ErrorStats (nothing scored) read as NaN rather than a perfect 0.
eval::ErrorStats OrNaN(eval::ErrorStats s) {
  if (s.n > 0) return s;
  s.rmse_x_m = s.rmse_y_m = s.rmse_z_m = s.rmse_yaw_deg = s.rmse_pos_m = kNaN;
  return s;
}

}  // namespace

double PooledRmseWithout(const std::vector<PairRow>& pairs, DroneId drone) {
  double sum = 0;
  size_t n = 0;
  for (const PairRow& p : pairs) {
    if (p.observer == drone || p.target == drone || p.n == 0) continue;
    sum += p.n * p.rmse_pos_m * p.rmse_pos_m;
    n += p.n;
  }
  return n ? std::sqrt(sum / n) : kNaN;
}

namespace {

// From `event` (log time) on: how long until every pair with `drone` keeps
// its error below `threshold_m` for a second; −1 if one never does.
double RecoveryTime(const SwarmLog& log, const eval::ReplayResult& result, DroneId drone,
                    Time event, double threshold_m, double max_gt_gap_s) {
  Time t0 = std::numeric_limits<double>::infinity();
  for (const auto& v : log.vio) t0 = std::min(t0, v.t);
  const double from = event - t0;
  std::map<std::pair<DroneId, DroneId>, std::vector<const ErrorSample*>> by_pair;
  const std::vector<ErrorSample> series = RealtimeErrorSeries(log, result, 10.0, max_gt_gap_s);
  for (const ErrorSample& e : series) {
    if ((e.observer == drone || e.target == drone) && e.t >= from) {
      by_pair[{e.observer, e.target}].push_back(&e);
    }
  }
  double worst = 0;
  for (DroneId other : log.meta.drones) {
    for (const auto& key : {std::make_pair(other, drone), std::make_pair(drone, other)}) {
      if (other == drone) continue;
      const auto it = by_pair.find(key);
      if (it == by_pair.end()) return -1;
      // The first second-long stretch below the threshold, without gaps.
      const auto& s = it->second;
      double tracked = -1;
      for (size_t k = 0, start = 0; k < s.size() && tracked < 0; ++k) {
        if (s[k]->err_pos_m >= threshold_m || (k > 0 && s[k]->t - s[k - 1]->t > 0.25)) {
          start = s[k]->err_pos_m >= threshold_m ? k + 1 : k;
          continue;
        }
        if (s[k]->t - s[start]->t >= 1.0) tracked = s[start]->t;
      }
      if (tracked < 0) return -1;
      worst = std::max(worst, tracked - from);
    }
  }
  return worst;
}

// A row with the cell's identity (run id, scenario, seed, strategy,
// pruning, window) and nothing measured yet.
RunRow CellRow(const ExperimentConfig& config, const ExperimentCell& cell) {
  RunRow r;
  r.run_id = RunId(config, cell);
  r.scenario = config.scenarios.at(cell.scenario).name;
  r.seed = cell.seed;
  r.strategy = marginalization::ToString(cell.strategy);
  r.pruning = cell.pruning;
  r.window = cell.window;
  return r;
}

}  // namespace

RunRow SummarizeRun(const ExperimentConfig& config, const ExperimentCell& cell,
                    const eval::EvalReport& report, const eval::ReplayResult& result,
                    const RunConfig& run_config, const SwarmLog& log) {
  RunRow r = CellRow(config, cell);
  r.realtime = OrNaN(report.realtime);
  r.solve = OrNaN(report.solve);
  r.solves = report.solves;
  r.solve_ms_median = report.solves ? report.solve_ms_median : kNaN;
  r.solve_ms_p95 = report.solves ? report.solve_ms_p95 : kNaN;
  std::vector<double> res, res0, var, var0, kf;
  for (const SolveStats& s : result.solves) {
    res.push_back(s.residuals);
    res0.push_back(s.residuals_before_pruning);
    var.push_back(s.variables);
    var0.push_back(s.variables_before_pruning);
    kf.push_back(s.keyframes);
  }
  using eval::Median;
  r.residuals = Median(res);
  r.residuals_before_pruning = Median(res0);
  r.variables = Median(var);
  r.variables_before_pruning = Median(var0);
  r.keyframes = Median(kf);
  r.init_time_s = report.init_time_s;
  r.uninitialized_pairs = report.uninitialized_pairs;
  r.wall_s = result.wall_s;
  r.replay_threads = run_config.threads;
  r.solver_threads = run_config.estimator.solver.num_threads;

  const ExperimentFault& fault = config.faults.at(cell.fault);
  r.fault = fault.name;
  r.scored_fraction = report.scored_fraction;
  for (const HealthEvent& e : result.health_events) {
    r.vio_jumps += e.kind == "vio_jump";
    r.silent_reports += e.kind == "silent";
    r.clock_warnings += e.kind == "clock_ahead" || e.kind == "clock_offset";
  }
  for (const eval::PairReport& p : report.pairs) {
    r.pairs.push_back({p.observer, p.target, p.realtime.n, p.realtime.rmse_pos_m,
                       p.realtime.rmse_yaw_deg, p.scored_fraction});
  }
  for (const RelativeEstimate& e : result.estimates) {
    r.nonfinite_estimates += !(e.pose.p().allFinite() && std::isfinite(e.pose.yaw()));
  }
  const sim::FaultOptions& f = fault.options;
  if (const std::optional<DroneId> d = f.FaultyDrone()) {
    r.fault_drone = *d;
    r.rmse_pos_m_unaffected = PooledRmseWithout(r.pairs, *d);
    const Time t = sim::FaultTime(f, log);
    const bool comes_back = f.lost_drone && f.back_after_s > 0;
    if (comes_back || !f.lost_drone) {
      r.recovery_s = RecoveryTime(log, result, *d, comes_back ? t + f.back_after_s : t,
                                  config.recovery_threshold_m, config.eval.max_gt_gap_s);
    }
  }
  return r;
}

std::vector<ErrorSample> RealtimeErrorSeries(const SwarmLog& log, const eval::ReplayResult& result,
                                             double rate_hz, double max_gt_gap_s) {
  const eval::GroundTruth gt(log, max_gt_gap_s);
  // The same time origin as Evaluate's init_time_s.
  Time t0 = std::numeric_limits<double>::infinity();
  for (const auto& v : log.vio) t0 = std::min(t0, v.t);
  if (!std::isfinite(t0)) t0 = 0.0;
  std::vector<const RelativeEstimate*> pred;
  for (const auto& e : result.estimates) {
    if (e.kind == RelativeEstimate::Kind::kPrediction) pred.push_back(&e);
  }
  std::stable_sort(pred.begin(), pred.end(), [](const auto* a, const auto* b) {
    return std::tie(a->observer, a->target, a->t) < std::tie(b->observer, b->target, b->t);
  });
  // The first estimate of each pair in each 1/rate_hz bin of the log clock.
  std::map<std::pair<DroneId, DroneId>, int64_t> last_bin;
  std::vector<ErrorSample> out;
  for (const RelativeEstimate* e : pred) {
    const int64_t bin = static_cast<int64_t>(std::floor((e->t - t0) * rate_hz + 1e-6));
    const auto key = std::make_pair(e->observer, e->target);
    auto it = last_bin.find(key);
    if (it != last_bin.end() && it->second >= bin) continue;
    const auto truth = gt.Relative(e->observer, e->target, e->t);
    if (!truth) continue;
    last_bin[key] = bin;
    const Vector4 d = e->pose.Boxminus(*truth);
    out.push_back(
        {e->t - t0, e->observer, e->target, d.head<3>().norm(), std::abs(d[3]) * 180.0 / M_PI});
  }
  std::stable_sort(out.begin(), out.end(), [](const ErrorSample& a, const ErrorSample& b) {
    return std::tie(a.t, a.observer, a.target) < std::tie(b.t, b.observer, b.target);
  });
  return out;
}

namespace {

// The row of a run that threw: what it threw, and NaN for every figure.
RunRow FailedRow(const ExperimentConfig& config, const ExperimentCell& cell,
                 const std::string& what) {
  RunRow r = CellRow(config, cell);
  r.realtime = r.solve = OrNaN({});
  r.solve_ms_median = r.solve_ms_p95 = r.residuals = r.residuals_before_pruning = kNaN;
  r.variables = r.variables_before_pruning = r.keyframes = r.wall_s = kNaN;
  r.fault = config.faults.at(cell.fault).name;
  if (const auto d = config.faults.at(cell.fault).options.FaultyDrone()) r.fault_drone = *d;
  r.status = "error: " + what;
  return r;
}

// With --resume: the finished runs of the earlier experiment in `out_dir`,
// by cell (nullopt: to run). A run that failed, or whose time series is
// missing, runs again.
std::vector<std::optional<RunRow>> ResumedRows(const ExperimentConfig& config,
                                               const std::vector<ExperimentCell>& cells,
                                               const ExperimentOptions& options,
                                               const fs::path& out_dir,
                                               const std::string& config_text) {
  std::vector<std::optional<RunRow>> out(cells.size());
  if (!options.resume) return out;
  const fs::path saved = out_dir / "experiment.yaml";
  if (!config_text.empty() && fs::exists(saved) && io::ReadFileText(saved) != config_text) {
    throw ConfigError(saved.string() +
                      ": --resume with a different experiment config than this directory was "
                      "made with (use another --out, or run without --resume)");
  }
  if (!fs::exists(out_dir / "runs.csv")) return out;
  std::map<std::string, RunRow> earlier;
  for (RunRow& r : ReadRunsCsv(out_dir / "runs.csv", out_dir / "pairs.csv")) {
    earlier[r.run_id] = std::move(r);
  }
  for (size_t i = 0; i < cells.size(); ++i) {
    const auto it = earlier.find(RunId(config, cells[i]));
    if (it == earlier.end() || it->second.status != "ok") continue;
    if (options.write_timeseries &&
        !fs::exists(out_dir / "timeseries" / (it->second.run_id + ".csv"))) {
      continue;
    }
    out[i] = it->second;
  }
  return out;
}

// Replays one cell on `clean` (its faults applied to a copy), scores it, and
// writes its time series.
RunRow RunOneCell(const ExperimentConfig& config, const ExperimentCell& cell, const SwarmLog& clean,
                  bool single_threaded, const ExperimentOptions& options, const fs::path& out_dir,
                  const std::function<void(double)>& progress) {
  const sim::FaultOptions& fault = config.faults.at(cell.fault).options;
  std::optional<SwarmLog> faulty;
  if (fault.Any()) faulty = sim::ApplyFaults(clean, fault, cell.seed);
  const RunConfig rc = CellRunConfig(config, cell, single_threaded);
  const eval::ReplayResult result =
      RunMethod(faulty ? *faulty : clean, rc, progress, sim::ClockShifts(fault, clean));
  const eval::EvalReport ev = eval::Evaluate(clean, result, config.eval);
  RunRow row = SummarizeRun(config, cell, ev, result, rc, clean);
  if (options.write_timeseries) {
    WriteTimeseriesCsv(
        RealtimeErrorSeries(clean, result, config.timeseries_hz, config.eval.max_gt_gap_s),
        out_dir / "timeseries" / (row.run_id + ".csv"));
  }
  return row;
}

// runs.csv and pairs.csv with the rows finished so far.
void WriteOutputs(const std::vector<std::optional<RunRow>>& rows, const fs::path& out_dir) {
  std::vector<RunRow> so_far;
  for (const auto& row : rows) {
    if (row) so_far.push_back(*row);
  }
  WriteRunsCsv(so_far, out_dir / "runs.csv");
  WritePairsCsv(so_far, out_dir / "pairs.csv");
}

// The log of one (scenario, seed), made by the first cell that needs it
// (others wait on the mutex) and freed after its last cell.
struct LogSlot {
  std::mutex mu;
  std::shared_ptr<const SwarmLog> log;
  int remaining = 0;
};

}  // namespace

ExperimentResult RunExperiment(const ExperimentConfig& config, const ExperimentOptions& options,
                               const fs::path& out_dir, const std::string& config_text) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ExperimentCell> cells = ExpandGrid(config);
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(cells.size())));
  const bool single_threaded = options.jobs > 1;
  fs::create_directories(out_dir);
  io::RemoveStaleTemporaries(out_dir);
  if (options.write_timeseries) fs::create_directories(out_dir / "timeseries");
  std::vector<std::optional<RunRow>> rows =
      ResumedRows(config, cells, options, out_dir, config_text);
  if (!config_text.empty()) io::WriteFileAtomic(out_dir / "experiment.yaml", config_text);
  ExperimentResult r;
  r.resumed =
      std::count_if(rows.begin(), rows.end(), [](const auto& row) { return row.has_value(); });

  std::map<std::pair<size_t, uint64_t>, LogSlot> slots;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (!rows[i]) ++slots[{cells[i].scenario, cells[i].seed}].remaining;
  }
  std::mutex rows_mu;
  std::atomic<size_t> n_done{r.resumed};
  std::vector<std::atomic<double>> worker_fraction(jobs);
  for (auto& f : worker_fraction) f = 0.0;
  auto report = [&](size_t finished) {
    if (!options.progress) return;
    double sum = static_cast<double>(finished);
    for (const auto& f : worker_fraction) sum += f.load();
    options.progress(sum / cells.size(), fmt::format("{}/{} runs", finished, cells.size()));
  };

  auto run_cell = [&](int worker, size_t i) {
    const ExperimentCell& cell = cells[i];
    LogSlot& slot = slots.at({cell.scenario, cell.seed});
    RunRow row;
    try {
      std::shared_ptr<const SwarmLog> log;
      {
        std::lock_guard<std::mutex> lock(slot.mu);
        if (!slot.log) {
          slot.log = std::make_shared<const SwarmLog>(SimulateScenarioLog(
              sim::LoadScenario(config.scenarios[cell.scenario].source), cell.seed));
        }
        log = slot.log;
      }
      row = RunOneCell(config, cell, *log, single_threaded, options, out_dir, [&](double f) {
        worker_fraction[worker] = f;
        report(n_done.load());
      });
    } catch (const std::exception& e) {
      row = FailedRow(config, cell, e.what());
    }
    {
      std::lock_guard<std::mutex> lock(slot.mu);
      if (--slot.remaining == 0) slot.log.reset();
    }
    worker_fraction[worker] = 0.0;
    size_t finished;
    {
      // runs.csv is rewritten after every run so that an interrupted
      // experiment keeps what it finished (and --resume can skip it).
      std::lock_guard<std::mutex> lock(rows_mu);
      rows[i] = std::move(row);
      finished = ++n_done;
      WriteOutputs(rows, out_dir);
    }
    report(finished);
  };
  std::atomic<size_t> next{0};
  std::vector<std::thread> threads;
  for (int w = 0; w < jobs; ++w) {
    threads.emplace_back([&, w]() {
      for (size_t i = next++; i < cells.size(); i = next++) {
        if (!rows[i]) run_cell(w, i);
      }
    });
  }
  for (auto& t : threads) t.join();

  WriteOutputs(rows, out_dir);
  for (auto& row : rows) r.rows.push_back(std::move(*row));
  for (const RunRow& row : r.rows) r.errors += row.status != "ok";
  io::WriteFileAtomic(out_dir / "summary.md",
                      "# Experiment summary\n\n" + FormatSummaryMarkdown(r.rows, jobs));
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.jobs = jobs;
  return r;
}

}  // namespace swarmfuse::apps
