// Speed-ups that survive a shared machine (issue 15): configurations A and B
// are solved alternately on their own windows, A B B A A B …, in one
// process, and the figure is the median of the per-pair ratios t_A / t_B
// with its interquartile range. Load that changes over seconds hits both
// members of a pair alike and cancels; timing A and B minutes apart does not.
//
// Names read Paired/<what>/A:<case>/B:<case> (cases as in solve_case.h,
// without the "Solve/" prefix). Each benchmark runs once: kWarmupPairs, then
// pairs until both kMinPairs and kMinSeconds are reached.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "benchmarks/solve_case.h"
#include "eval/statistics.h"

namespace swarmfuse::bench {
namespace {

using marginalization::MarginalizationStrategy;
using Pruning = SolveCase::Pruning;

constexpr int kWarmupPairs = 3;
constexpr int kMinPairs = 31;
constexpr double kMinSeconds = 2.0;

struct PairCase {
  std::string what;
  SolveCase a, b;  // the figure is how much faster b is than a
};

struct Side {
  Window* w;
  SolverOptions so;
  const std::map<VariableKey, Pose4>* start;
  std::vector<double> ms;
  SolveReport last;
};

bool SetUp(benchmark::State& state, const SolveCase& c, Side* s) {
  s->w = GetWindow(state, c);
  if (!s->w) return false;
  s->so = c.Solver(*s->w);
  s->start = c.warm ? &s->w->warm : &s->w->cold;
  return true;
}

// One timed solve of `s`; false (after reporting) when it is not usable.
bool Run(benchmark::State& state, Side* s, bool keep) {
  const double t = TimedSolve(s->w, *s->start, s->so, &s->last);
  if (!s->last.usable) {
    state.SkipWithError(("solve not usable: " + s->last.message).c_str());
    return false;
  }
  if (keep) s->ms.push_back(1e3 * t);
  return true;
}

void Report(benchmark::State& state, const Side& a, const Side& b) {
  std::vector<double> ratio(a.ms.size());
  for (size_t i = 0; i < ratio.size(); ++i) ratio[i] = a.ms[i] / b.ms[i];
  auto& c = state.counters;
  c["pairs"] = static_cast<double>(ratio.size());
  c["ratio_median"] = eval::Quantile(ratio, 0.5);
  c["ratio_q25"] = eval::Quantile(ratio, 0.25);
  c["ratio_q75"] = eval::Quantile(ratio, 0.75);
  c["a_median_ms"] = eval::Quantile(a.ms, 0.5);
  c["b_median_ms"] = eval::Quantile(b.ms, 0.5);
  c["a_iterations"] = a.last.iterations;
  c["b_iterations"] = b.last.iterations;
  // Rows (scalar residuals), blocks and variables: what the paper counts.
  c["a_rows"] = a.last.residuals;
  c["b_rows"] = b.last.residuals;
  c["a_blocks"] = a.last.residual_blocks;
  c["b_blocks"] = b.last.residual_blocks;
  c["a_variables"] = a.last.variables;
  c["b_variables"] = b.last.variables;
}

void BM_Paired(benchmark::State& state, PairCase p) {
  Side a, b;
  if (!SetUp(state, p.a, &a) || !SetUp(state, p.b, &b)) return;
  for (auto _ : state) {
    double spent = 0;
    for (int i = 0; i < kWarmupPairs + kMinPairs || spent < kMinSeconds; ++i) {
      const bool keep = i >= kWarmupPairs;
      // ABBA: neither side always runs first (caches, frequency ramps).
      Side* first = i % 2 == 0 ? &a : &b;
      Side* second = first == &a ? &b : &a;
      if (!Run(state, first, keep) || !Run(state, second, keep)) return;
      if (keep) spent += 1e-3 * (a.ms.back() + b.ms.back());
    }
    state.SetIterationTime(spent);
  }
  a.w->Restore(a.w->warm);
  b.w->Restore(b.w->warm);
  Report(state, a, b);
}

void Add(const PairCase& p) {
  const std::string name =
      "Paired/" + p.what + "/A:" + p.a.Name().substr(6) + "/B:" + p.b.Name().substr(6);
  benchmark::RegisterBenchmark(name.c_str(), BM_Paired, p)
      ->UseManualTime()
      ->Iterations(1)
      ->Unit(benchmark::kMillisecond);
}

// At 5 drones × 100 keyframes: the headline, pruning, and every toggle of
// the proposed configuration against it.
void AddHeadline(int n, int m) {
  SolveCase proposed;
  proposed.n = n;
  proposed.m = m;
  Add({"paper_faithful", PaperFaithful(n, m), proposed});
  SolveCase c = proposed;
  c.pruning = Pruning::kOff;
  Add({"pruning", c, proposed});
  c = proposed;
  c.jacobians = JacobianMode::kAutoDiff;
  Add({"analytic_jacobians", c, proposed});
  c = proposed;
  c.marginalization = MarginalizationStrategy::kDrop;
  Add({"schur_vs_drop", c, proposed});
  c = proposed;
  c.paper_solver = true;
  Add({"solver_settings", c, proposed});
  c = proposed;
  c.stacked = false;
  Add({"stacked_blocks", c, proposed});
  // Solver choices of issue 15, each against the default (B is the variant).
  SolveCase v = proposed;
  v.solver_variant = "eigen_sparse";
  Add({"eigen_sparse", proposed, v});
  v.solver_variant = "cx_sparse";
  Add({"cx_sparse", proposed, v});
  v.solver_variant = "dogleg";
  Add({"dogleg", proposed, v});
  v.solver_variant = "one_thread";
  Add({"one_thread", proposed, v});
  // The two defaults of the fast solve, each turned back (A is the variant).
  v.solver_variant = "no_early_stop";
  Add({"early_stop", v, proposed});
  v.solver_variant = "jacobi_scaling";
  Add({"no_jacobi_scaling", v, proposed});
}

// The paper's hover pruning, exactly, in the paper-faithful pipeline and in
// ours, on the benchmark flight and on two built-in scenarios.
void AddPaperPruning(int m) {
  for (const std::string scenario : {"bench", "five_drone_sequential", "five_drone_formation"}) {
    SolveCase off = PaperFaithful(5, m);
    off.scenario = scenario;
    SolveCase on = off;
    on.pruning = Pruning::kPaper;
    Add({"paper_pruning_in_paper_faithful", off, on});
    SolveCase ours;
    ours.m = m;
    ours.scenario = scenario;
    ours.pruning = Pruning::kOff;
    SolveCase ours_on = ours;
    ours_on.pruning = Pruning::kPaper;
    Add({"paper_pruning_in_proposed", ours, ours_on});
    ours_on.pruning = Pruning::kOn;
    Add({"pruning_in_proposed", ours, ours_on});
  }
}

}  // namespace
}  // namespace swarmfuse::bench

int main(int argc, char** argv) {
  swarmfuse::bench::AddHeadline(5, 100);
  swarmfuse::bench::AddPaperPruning(100);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
