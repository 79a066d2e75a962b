#include "benchmarks/solve_case.h"

#include <time.h>

#include <chrono>
#include <stdexcept>

#include "apps/run_config.h"

namespace swarmfuse::bench {

using marginalization::MarginalizationStrategy;

namespace {
const char* PruningName(SolveCase::Pruning p) {
  switch (p) {
    case SolveCase::Pruning::kOff:
      return "off";
    case SolveCase::Pruning::kOn:
      return "on";
    case SolveCase::Pruning::kPaper:
      return "paper";
  }
  return "?";
}
}  // namespace

std::string SolveCase::Name() const {
  return std::string("Solve/config:") + (paper ? "paper" : "proposed") + "/n:" + std::to_string(n) +
         "/m:" + std::to_string(m) + "/pruning:" + PruningName(pruning) +
         "/start:" + (warm ? "warm" : "cold") + "/jac:" + JacobianModeName(jacobians) +
         "/marg:" + marginalization::ToString(marginalization) +
         "/solver:" + (paper_solver ? "paper" : "proposed") +
         "/blocks:" + (stacked ? "stacked" : "single") +
         (scenario == "bench" ? "" : "/log:" + scenario) +
         (solver_variant.empty() ? "" : "/variant:" + solver_variant);
}

std::string SolveCase::WindowKey() const {
  return std::string(paper ? "paper" : "proposed") + "/prune-" + PruningName(pruning) + "/" +
         JacobianModeName(jacobians) + "/" + marginalization::ToString(marginalization) +
         (stacked ? "/stacked" : "/single");
}

EstimatorOptions SolveCase::Options() const {
  EstimatorOptions o = paper ? apps::PaperEstimatorOptions() : EstimatorOptions{};
  o.pruning.enabled = pruning != Pruning::kOff;
  if (pruning == Pruning::kPaper) {
    o.pruning.max_span_s = 0;
    o.pruning.max_self_motion_m = 0;
    o.pruning.range_policy = HoverPruningOptions::RangePolicy::kDrop;
  }
  if (paper) return o;
  o.factors.stack_measurements = stacked;
  // One block per range takes a Ceres loss, on both sides of the residual.
  if (!stacked) o.factors.uwb_loss_long_only = false;
  o.factors.jacobians = jacobians;
  o.marginalization.strategy = marginalization;
  return o;
}

SolverOptions SolveCase::Solver(const Window& w) const {
  SolverOptions so =
      paper_solver ? apps::PaperEstimatorOptions().solver : w.estimator->options().solver;
  so.num_threads = 2;
  if (solver_variant == "eigen_sparse") {
    so.sparse_library = SolverOptions::SparseLibrary::kEigenSparse;
  } else if (solver_variant == "cx_sparse") {
    so.sparse_library = SolverOptions::SparseLibrary::kCxSparse;
  } else if (solver_variant == "dogleg") {
    so.trust_region = SolverOptions::TrustRegion::kDogleg;
  } else if (solver_variant == "one_thread") {
    so.num_threads = 1;
  } else if (solver_variant == "no_early_stop") {
    so.early_stop_decrease = 0;
  } else if (solver_variant == "jacobi_scaling") {
    so.jacobi_scaling = true;
  } else if (!solver_variant.empty()) {
    throw std::invalid_argument("unknown solver variant " + solver_variant);
  }
  return so;
}

SolveCase PaperCase(int n, int m, bool warm) {
  SolveCase c = PaperFaithful(n, m);
  c.paper = true;
  c.warm = warm;
  return c;
}

SolveCase PaperFaithful(int n, int m) {
  SolveCase c;
  c.n = n;
  c.m = m;
  c.pruning = SolveCase::Pruning::kOff;
  c.jacobians = JacobianMode::kAutoDiff;
  c.marginalization = MarginalizationStrategy::kDrop;
  c.paper_solver = true;
  c.stacked = false;
  return c;
}

Window* GetWindow(benchmark::State& state, const SolveCase& c) {
  try {
    return &CachedWindow(c.WindowKey(), c.n, c.Options(), c.m, c.scenario);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

double ProcessCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double TimedSolve(Window* w, const std::map<VariableKey, Pose4>& start, const SolverOptions& so,
                  SolveReport* report) {
  w->Restore(start);
  // SolveWith is SwarmEstimator::SolveNow without its stats.
  const auto t0 = std::chrono::steady_clock::now();
  *report = w->estimator->SolveWith(so);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace swarmfuse::bench
