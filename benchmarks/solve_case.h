// One benchmarked solve configuration, shared by the solve benchmark and the
// interleaved pairs (paired_benchmark.cc).
//
// Names read
//   Solve/config:C/n:N/m:M/pruning:P/start:S/jac:J/marg:G/solver:V/blocks:B
// plus "/log:L" for a window of a built-in scenario. The paper-faithful
// baseline is config:proposed with jac:autodiff, marg:drop, pruning:off,
// solver:paper (rebuilt problem, its iteration limit and tolerances) and
// blocks:single (one residual block per measurement): the same log and
// measurements, the original's implementation choices. config:paper
// additionally builds its window by the paper's own keyframe rules, without
// intermediate measurements or robust losses. pruning:paper is the paper's
// hover pruning exactly: no span or self-motion limit on a merged variable.
#ifndef SWARMFUSE_BENCHMARKS_SOLVE_CASE_H_
#define SWARMFUSE_BENCHMARKS_SOLVE_CASE_H_

#include <benchmark/benchmark.h>

#include <string>

#include "benchmarks/window_fixture.h"
#include "estimator/swarm_estimator.h"
#include "marginalization/strategy.h"

namespace swarmfuse::bench {

struct SolveCase {
  enum class Pruning { kOff, kOn, kPaper };
  bool paper = false;  // the paper's keyframe rules (config:paper)
  int n = 5;
  int m = 100;
  Pruning pruning = Pruning::kOn;
  bool warm = true;
  JacobianMode jacobians = JacobianMode::kAnalytic;
  marginalization::MarginalizationStrategy marginalization =
      marginalization::MarginalizationStrategy::kSchur;
  bool paper_solver = false;
  bool stacked = true;             // one block per variable pair (false: per measurement)
  std::string scenario = "bench";  // WindowLog's name
  // A change of the solver settings alone (same window): "" (none),
  // "eigen_sparse", "cx_sparse", "dogleg", "one_thread", "no_early_stop"
  // (early_stop_decrease 0) or "jacobi_scaling" (on).
  std::string solver_variant;

  std::string Name() const;
  // Everything that changes the window's contents: solves of one window
  // differ only in start values and solver settings.
  std::string WindowKey() const;
  EstimatorOptions Options() const;
  // The solver settings of this case on its window.
  SolverOptions Solver(const Window& w) const;
};

// config:paper with the paper's solver and blocks (pruning off).
SolveCase PaperCase(int n, int m, bool warm);
// Paper-faithful on our window: the original's implementation choices on
// the same log and measurements as the proposed configuration.
SolveCase PaperFaithful(int n, int m);

// The window of `c`, or nullptr after reporting why it cannot be had.
Window* GetWindow(benchmark::State& state, const SolveCase& c);

// CPU time of the whole process (Ceres' worker threads included), in s: on a
// loaded machine it tracks the work done better than wall time.
double ProcessCpuSeconds();

// One solve of `w` from `start` with `so`: its wall time in s.
double TimedSolve(Window* w, const std::map<VariableKey, Pose4>& start, const SolverOptions& so,
                  SolveReport* report);

}  // namespace swarmfuse::bench

#endif  // SWARMFUSE_BENCHMARKS_SOLVE_CASE_H_
