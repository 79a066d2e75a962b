// Solve time of one full sliding window, plus the other per-keyframe costs
// (marginalization, problem construction) and one whole decentralized replay.
//
// Windows come from simulated logs with fixed seeds (window_fixture.h). Each
// Solve benchmark restores the same start values before every solve, so all
// iterations do the same work: `start:warm` is what the estimator itself
// starts from (the previous solution plus the new keyframe's predictions),
// `start:cold` is every free variable re-predicted from the alignments.
//
// By default only a subset runs (see RegisterDefault); --full_grid registers
// every combination, to be narrowed with --benchmark_filter. Names and the
// configurations: benchmarks/solve_case.h. Speed-ups are taken from the
// interleaved pairs of paired_benchmark.cc, not from these absolute times.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "apps/run_config.h"
#include "benchmarks/solve_case.h"
#include "benchmarks/window_fixture.h"
#include "eval/statistics.h"
#include "marginalization/marginalize.h"
#include "sim/simulator.h"

namespace swarmfuse::bench {
namespace {

using marginalization::MarginalizationStrategy;

const std::vector<int> kDrones = {2, 3, 5, 8, 10};
const std::vector<int> kKeyframes = {20, 50, 100};
// The proposed configuration's grid goes further (issue 15 §6: scale).
const std::vector<int> kScaleDrones = {2, 3, 5, 8, 10, 16};
const std::vector<int> kScaleKeyframes = {20, 50, 100, 200};
using Pruning = SolveCase::Pruning;

// Quantiles as every table computes them; no sample reads as 0 ms.
double Percentile(const std::vector<double>& v, double q) {
  return v.empty() ? 0.0 : eval::Quantile(v, q);
}

void BM_Solve(benchmark::State& state, SolveCase c) {
  Window* w = GetWindow(state, c);
  if (!w) return;
  const SolverOptions so = c.Solver(*w);
  const auto& start = c.warm ? w->warm : w->cold;

  std::vector<double> wall_ms, cpu_ms;
  double iterations = 0, jac = 0, lin = 0, res = 0, build = 0, wall = 0;
  SolveReport last;
  for (auto _ : state) {
    const double c0 = ProcessCpuSeconds();
    const double s = TimedSolve(w, start, so, &last);
    cpu_ms.push_back(1e3 * (ProcessCpuSeconds() - c0));
    state.SetIterationTime(s);
    if (!last.usable) {
      state.SkipWithError(("solve not usable: " + last.message).c_str());
      break;
    }
    wall_ms.push_back(1e3 * s);
    wall += 1e3 * s;
    iterations += last.iterations;
    jac += last.jacobian_ms;
    lin += last.linear_solver_ms;
    res += last.residual_ms;
    build += last.build_ms;
  }
  w->Restore(w->warm);
  if (wall_ms.empty()) return;
  const double k = static_cast<double>(wall_ms.size());
  auto& ctr = state.counters;
  ctr["n"] = c.n;
  ctr["m"] = c.m;
  ctr["iterations"] = iterations / k;
  ctr["residual_blocks"] = last.residual_blocks;
  ctr["residuals"] = last.residuals;
  ctr["variables"] = last.variables;
  ctr["residual_blocks_unpruned"] = w->residuals_before_pruning;
  ctr["variables_unpruned"] = w->variables_before_pruning;
  ctr["median_ms"] = Percentile(wall_ms, 0.5);
  ctr["p90_ms"] = Percentile(wall_ms, 0.9);
  ctr["min_ms"] = *std::min_element(wall_ms.begin(), wall_ms.end());
  ctr["cpu_median_ms"] = Percentile(cpu_ms, 0.5);
  ctr["jacobian_ms"] = jac / k;
  ctr["linear_ms"] = lin / k;
  ctr["residual_ms"] = res / k;
  ctr["build_ms"] = build / k;
  // Shares of the wall time; "other" is Ceres' preprocessing and
  // trust-region bookkeeping plus our restore-free Solve overhead.
  ctr["jacobian_share"] = jac / wall;
  ctr["linear_share"] = lin / wall;
  ctr["residual_share"] = res / wall;
  ctr["build_share"] = build / wall;
  ctr["other_share"] = std::max(0.0, 1.0 - (jac + lin + res + build) / wall);
  ctr["log_time_s"] = w->log_time_s;
  // The estimator's own iterations on that solve: equal to `iterations` for
  // a warm start when the start state was reconstructed right.
  ctr["estimator_iterations"] = w->iterations;
}

// The marginalization math of one step: the oldest variable of every drone
// (one keyframe's worth) eliminated from all factors touching them, as
// SwarmEstimator::Marginalize does it; views are built inside the loop too.
void BM_Marginalize(benchmark::State& state, int n, int m, MarginalizationStrategy strategy) {
  SolveCase c;
  c.n = n;
  c.m = m;
  c.marginalization = strategy;
  Window* w = GetWindow(state, c);
  if (!w) return;
  w->Restore(w->warm);
  const SlidingWindowGraph& g = w->estimator->graph();
  std::vector<VariableKey> to_remove, gathered;
  std::set<DroneId> done;
  for (const auto& key : g.Variables()) {  // oldest first
    if (!done.insert(key.drone).second) continue;
    gathered.push_back(key);
    if (!g.IsConstant(key)) to_remove.push_back(key);
  }
  marginalization::MarginalizationOptions mo = w->estimator->options().marginalization;
  marginalization::MarginalizationTransaction tx;
  size_t factors = 0;
  for (auto _ : state) {
    const std::vector<marginalization::FactorView> views = g.ViewsOfFactorsTouching(gathered);
    tx = marginalization::Marginalize(views, to_remove, mo);
    factors = views.size();
    benchmark::DoNotOptimize(tx);
  }
  state.counters["n"] = n;
  state.counters["m"] = m;
  state.counters["factors"] = static_cast<double>(factors);
  state.counters["removed_dim"] = tx.summary.removed_dim;
  state.counters["kept_dim"] = tx.summary.kept_dim;
}

// Building a fresh ceres::Problem from the graph, as reuse_problem=false does
// before every solve (its destruction included, as in the rebuilt solve).
void BM_BuildProblem(benchmark::State& state, int n, int m) {
  SolveCase c;
  c.n = n;
  c.m = m;
  Window* w = GetWindow(state, c);
  if (!w) return;
  const SlidingWindowGraph& g = w->estimator->graph();
  const std::vector<FactorId> ids = g.Factors();
  ceres::Problem::Options po;  // as SlidingWindowGraph::ProblemOptions
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.enable_fast_removal = true;
  std::vector<double*> blocks;
  for (auto _ : state) {
    ceres::Problem p(po);
    for (FactorId id : ids) {
      const FactorInfo info = g.Factor(id);
      blocks.clear();
      // The problem only stores the pointers; nothing is solved here.
      for (const auto& k : *info.keys) blocks.push_back(const_cast<double*>(g.ValueData(k)));
      p.AddResidualBlock(const_cast<ceres::CostFunction*>(info.cost),
                         const_cast<ceres::LossFunction*>(info.loss), blocks);
      for (size_t i = 0; i < blocks.size(); ++i) {
        if (g.IsConstant((*info.keys)[i])) p.SetParameterBlockConstant(blocks[i]);
      }
    }
    benchmark::DoNotOptimize(p.NumResidualBlocks());
  }
  state.counters["n"] = n;
  state.counters["m"] = m;
  state.counters["residual_blocks"] = static_cast<double>(ids.size());
}

// One decentralized replay of a built-in log: every drone's estimator, the
// comm model on, 2 replay threads, each estimator's Ceres on 2 threads.
void BM_Replay(benchmark::State& state, std::string preset, bool pruning) {
  static const SwarmLog log = sim::SimulateScenario("five_drone_formation", kSeed);
  apps::RunConfig cfg = apps::PresetConfig(preset);
  cfg.estimator.pruning.enabled = pruning;
  cfg.estimator.solver.num_threads = 2;
  cfg.threads = 2;
  double rtf = 0, wall = 0, duration = 0, cpu = 0;
  std::vector<double> solve_ms;
  size_t solves = 0;
  for (auto _ : state) {
    const double c0 = ProcessCpuSeconds();
    const eval::ReplayResult r = apps::RunMethod(log, cfg);
    cpu += ProcessCpuSeconds() - c0;
    state.SetIterationTime(r.wall_s);
    wall += r.wall_s;
    duration = r.log_duration_s;
    rtf += r.log_duration_s / r.wall_s;
    solves = r.solves.size();
    solve_ms.clear();
    for (const auto& s : r.solves) solve_ms.push_back(s.solve_ms);
  }
  const double k = static_cast<double>(state.iterations());
  state.counters["real_time_factor"] = rtf / k;
  state.counters["log_duration_s"] = duration;
  state.counters["wall_s"] = wall / k;
  state.counters["cpu_s"] = cpu / k;
  // The factor two cores would reach if they were ours alone and kept busy:
  // an upper bound that does not depend on what else the machine runs.
  state.counters["cpu_bound_real_time_factor"] = duration / (cpu / k / 2.0);
  state.counters["solves"] = static_cast<double>(solves);
  state.counters["solve_median_ms"] = Percentile(solve_ms, 0.5);
  state.counters["solve_p90_ms"] = Percentile(solve_ms, 0.9);
}

void AddSolve(const SolveCase& c, std::set<std::string>* seen) {
  const std::string name = c.Name();
  if (!seen->insert(name).second) return;
  auto* b = benchmark::RegisterBenchmark(name.c_str(), BM_Solve, c)
                ->UseManualTime()
                ->MeasureProcessCPUTime()
                ->Unit(benchmark::kMillisecond);
  // The headline cell, and every toggle on it, three times: the report takes
  // the median, which damps load spikes from other jobs.
  if (c.n == 5 && c.m == 100) b->Repetitions(3);
}

void AddOthers(bool full) {
  for (int n : kDrones) {
    for (int m : kKeyframes) {
      const std::string cell = "/n:" + std::to_string(n) + "/m:" + std::to_string(m);
      benchmark::RegisterBenchmark(("Marginalize/strategy:schur" + cell).c_str(), BM_Marginalize, n,
                                   m, MarginalizationStrategy::kSchur)
          ->MeasureProcessCPUTime()
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("BuildProblem" + cell).c_str(), BM_BuildProblem, n, m)
          ->MeasureProcessCPUTime()
          ->Unit(benchmark::kMillisecond);
    }
  }
  std::vector<std::pair<std::string, bool>> replays = {{"proposed", true}, {"proposed", false}};
  if (full) replays.push_back({"paper", false});
  for (const auto& [preset, pruning] : replays) {
    const std::string name =
        "Replay/five_drone_formation/config:" + preset + "/pruning:" + (pruning ? "on" : "off");
    benchmark::RegisterBenchmark(name.c_str(), BM_Replay, preset, pruning)
        ->UseManualTime()
        ->Iterations(1)
        ->Unit(benchmark::kSecond);
  }
}

// The default set: the n×m grid of the proposed configuration (up to 16 drones
// and 200 keyframes) with pruning
// off and on; at 5×100 every other toggle once against proposed + pruning;
// the paper configuration along n (m = 100) and along m (n = 5).
void RegisterDefault() {
  std::set<std::string> seen;
  for (int n : kScaleDrones) {
    for (int m : kScaleKeyframes) {
      for (Pruning pruning : {Pruning::kOff, Pruning::kOn}) {
        SolveCase c;
        c.n = n;
        c.m = m;
        c.pruning = pruning;
        AddSolve(c, &seen);
      }
    }
  }
  for (Pruning pruning : {Pruning::kOn, Pruning::kOff}) {
    SolveCase base;
    base.pruning = pruning;
    SolveCase c = base;
    c.warm = false;
    AddSolve(c, &seen);
    c = base;
    c.jacobians = JacobianMode::kAutoDiff;
    AddSolve(c, &seen);
    c = base;
    c.marginalization = MarginalizationStrategy::kDrop;
    AddSolve(c, &seen);
    c = base;
    c.paper_solver = true;
    AddSolve(c, &seen);
    c = base;
    c.stacked = false;
    AddSolve(c, &seen);
  }
  // Paper-faithful, and the paper's settings on our window (same
  // measurements), along n at m = 100 and along m at n = 5.
  for (int n : kDrones) {
    AddSolve(PaperCase(n, 100, true), &seen);
    AddSolve(PaperFaithful(n, 100), &seen);
  }
  for (int m : kKeyframes) {
    AddSolve(PaperCase(5, m, true), &seen);
    AddSolve(PaperFaithful(5, m), &seen);
  }
  AddSolve(PaperCase(5, 100, false), &seen);
  AddOthers(false);
}

void RegisterFull() {
  std::set<std::string> seen;
  for (int n : kDrones) {
    for (int m : kKeyframes) {
      for (bool warm : {true, false}) {
        AddSolve(PaperCase(n, m, warm), &seen);
        for (Pruning pruning : {Pruning::kOff, Pruning::kOn}) {
          for (JacobianMode j : {JacobianMode::kAnalytic, JacobianMode::kAutoDiff}) {
            for (MarginalizationStrategy s :
                 {MarginalizationStrategy::kSchur, MarginalizationStrategy::kDrop}) {
              for (bool paper_solver : {false, true}) {
                for (bool stacked : {true, false}) {
                  SolveCase c;
                  c.n = n;
                  c.m = m;
                  c.pruning = pruning;
                  c.warm = warm;
                  c.jacobians = j;
                  c.marginalization = s;
                  c.paper_solver = paper_solver;
                  c.stacked = stacked;
                  AddSolve(c, &seen);
                }
              }
            }
          }
        }
      }
    }
  }
  AddOthers(true);
}

}  // namespace
}  // namespace swarmfuse::bench

int main(int argc, char** argv) {
  // Our own flag, taken out before Google Benchmark parses the rest.
  bool full = false;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--full_grid") == 0) {
      full = true;
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  if (full) {
    swarmfuse::bench::RegisterFull();
  } else {
    swarmfuse::bench::RegisterDefault();
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("load_average", [] {
    double l[3] = {0, 0, 0};
    return getloadavg(l, 3) == 3
               ? std::to_string(l[0]) + " " + std::to_string(l[1]) + " " + std::to_string(l[2])
               : std::string("unknown");
  }());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
