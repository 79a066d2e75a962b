// The physical limit of one linear solve (issue 15 §4): the flops of one
// sparse Cholesky of the benchmark window's normal equations, the measured
// time per linear solve of the proposed warm solve, and the share of this
// machine's measured peak that it reaches.
//
// The normal equations JᵀJ have a dense 4×4 block for every pair of free
// variables that share a factor. Their fill is counted with Eigen's AMD
// ordering and a simplicial LLᵀ: flops = Σ_j η_j (η_j + 3), η_j the
// below-diagonal nonzeros of column j of L (a multiply-add counted as two
// flops). CHOLMOD's own ordering (and its supernodal kernels) may differ:
// the figure is the fill of a good ordering, not CHOLMOD's exact one. The
// peak is one core's dense matrix product (Eigen, 384², double).
//
//   build/benchmarks/limit_benchmark
#include <benchmark/benchmark.h>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "benchmarks/solve_case.h"
#include "benchmarks/window_fixture.h"

namespace swarmfuse::bench {
namespace {

// Σ_j η_j (η_j + 3) of the Cholesky factor of the window's JᵀJ pattern,
// and L's nonzeros.
std::pair<double, double> CholeskyFlops(const SlidingWindowGraph& graph) {
  std::map<VariableKey, int> index;
  for (const VariableKey& k : graph.Variables()) {
    if (!graph.IsConstant(k)) index.emplace(k, static_cast<int>(index.size()));
  }
  std::set<std::pair<int, int>> blocks;  // (row, col) of the lower triangle
  for (FactorId f : graph.Factors()) {
    std::vector<int> vars;
    for (const VariableKey& k : *graph.Factor(f).keys) {
      const auto it = index.find(k);
      if (it != index.end()) vars.push_back(it->second);
    }
    for (int a : vars) {
      for (int b : vars) blocks.emplace(std::max(a, b), std::min(a, b));
    }
  }
  const int n = 4 * static_cast<int>(index.size());
  std::vector<Eigen::Triplet<double>> t;
  for (const auto& [r, c] : blocks) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        const int row = 4 * r + i, col = 4 * c + j;
        if (row > col) t.emplace_back(row, col, 0.01);
      }
    }
  }
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, 100.0);  // diagonally dominant: SPD
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> llt;
  llt.compute(A.selfadjointView<Eigen::Lower>());
  const Eigen::SparseMatrix<double> L = llt.matrixL();
  double flops = 0;
  for (int j = 0; j < n; ++j) {
    const double eta = L.outerIndexPtr()[j + 1] - L.outerIndexPtr()[j] - 1;  // below the diagonal
    flops += eta * (eta + 3);
  }
  return {flops, static_cast<double>(L.nonZeros())};
}

// One core's dense double matrix product, best of a few, in GFLOP/s.
double PeakGflops() {
  constexpr int kN = 384;
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(kN, kN), b = Eigen::MatrixXd::Random(kN, kN);
  Eigen::MatrixXd c(kN, kN);
  double best = 0;
  for (int r = 0; r < 10; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    c.noalias() = a * b;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(c.data());
    best = std::max(best, 2.0 * kN * kN * kN / s * 1e-9);
  }
  return best;
}

void BM_CholeskyLimit(benchmark::State& state) {
  const SolveCase c;  // proposed, pruning on, warm, 5 × 100
  Window* w = GetWindow(state, c);
  if (!w) return;
  const SolverOptions so = c.Solver(*w);
  std::vector<double> per_solve_ms;
  SolveReport last;
  for (auto _ : state) {
    state.SetIterationTime(TimedSolve(w, w->warm, so, &last));
    // Each iteration, successful or not, solves the linear system once.
    if (last.iterations > 0) per_solve_ms.push_back(last.linear_solver_ms / last.iterations);
  }
  w->Restore(w->warm);
  if (per_solve_ms.empty()) return;
  std::sort(per_solve_ms.begin(), per_solve_ms.end());
  const double ms = per_solve_ms[per_solve_ms.size() / 2];
  const auto [flops, nnz] = CholeskyFlops(w->estimator->graph());
  const double peak = PeakGflops();
  auto& ctr = state.counters;
  ctr["variables"] = last.variables;
  ctr["unknowns"] = 4.0 * last.variables;
  ctr["L_nonzeros"] = nnz;
  ctr["cholesky_mflop"] = flops * 1e-6;
  ctr["linear_solve_ms"] = ms;
  ctr["achieved_gflops"] = flops / (ms * 1e-3) * 1e-9;
  ctr["peak_gflops"] = peak;
  ctr["share_of_peak"] = flops / (ms * 1e-3) * 1e-9 / peak;
}

BENCHMARK(BM_CholeskyLimit)->UseManualTime()->MinTime(2.0)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace swarmfuse::bench

BENCHMARK_MAIN();
