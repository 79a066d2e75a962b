// SlidingWindowGraph: costs, the solve and the Jacobian.
#include <chrono>
#include <limits>

#include "graph/sliding_window_graph.h"

namespace swarmfuse {

Eigen::VectorXd SlidingWindowGraph::FactorResidual(FactorId id) const {
  const FactorRecord& f = GetFactor(id);
  std::vector<const double*> blocks;
  for (const auto& k : f.keys) blocks.push_back(Get(k).value.data());
  Eigen::VectorXd r(f.cost()->num_residuals());
  if (!f.cost()->Evaluate(const_cast<double* const*>(blocks.data()), r.data(), nullptr)) {
    r.setConstant(std::numeric_limits<double>::infinity());
  }
  return r;
}

double SlidingWindowGraph::FactorCost(FactorId id, bool with_loss) const {
  const Eigen::VectorXd r = FactorResidual(id);
  const double s = r.squaredNorm();
  const auto* loss = GetFactor(id).loss.get();
  if (with_loss && loss) {
    double rho[3];
    loss->Evaluate(s, rho);
    return 0.5 * rho[0];
  }
  return 0.5 * s;
}

double SlidingWindowGraph::TotalCost(const std::vector<FactorId>* subset) const {
  double c = 0.0;
  if (subset) {
    for (FactorId id : *subset) c += FactorCost(id, true);
  } else {
    for (const auto& [id, f] : factors_) c += FactorCost(id, true);
  }
  return c;
}

void SlidingWindowGraph::WrapYaws() {
  for (auto& [k, v] : variables_) v->value[3] = WrapAngle(v->value[3]);
}

namespace {

// Ends a solve after a successful step that lowered the cost by less than
// `fraction` of it (SolverOptions::early_stop_decrease).
class EarlyStop final : public ceres::IterationCallback {
 public:
  explicit EarlyStop(double fraction) : fraction_(fraction) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const double before = s.cost + s.cost_change;
    if (s.iteration > 0 && s.step_is_successful && s.cost_change < fraction_ * before) {
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  double fraction_;
};

}  // namespace

SolveReport SlidingWindowGraph::Solve(const SolverOptions& options) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  switch (options.sparse_library) {
    case SolverOptions::SparseLibrary::kSuiteSparse:
      so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
      break;
    case SolverOptions::SparseLibrary::kEigenSparse:
      so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
      break;
    case SolverOptions::SparseLibrary::kCxSparse:
      so.sparse_linear_algebra_library_type = ceres::CX_SPARSE;
      break;
  }
  so.trust_region_strategy_type = options.trust_region == SolverOptions::TrustRegion::kDogleg
                                      ? ceres::DOGLEG
                                      : ceres::LEVENBERG_MARQUARDT;
  so.num_threads = options.num_threads;
  so.max_num_iterations = options.max_iterations;
  // Ceres has no "unlimited"; its own default is 1e9 s.
  so.max_solver_time_in_seconds = options.max_time_s > 0 ? options.max_time_s : 1e9;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.jacobi_scaling = options.jacobi_scaling;
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  EarlyStop early_stop(options.early_stop_decrease);
  if (options.early_stop_decrease > 0) so.callbacks.push_back(&early_stop);
  return Solve(so, options.reuse_problem);
}

SolveReport SlidingWindowGraph::Solve(const ceres::Solver::Options& options, bool reuse_problem) {
  SolveReport report;
  ceres::Problem* problem = problem_.get();
  std::unique_ptr<ceres::Problem> fresh;
  if (!reuse_problem) {
    const auto t0 = std::chrono::steady_clock::now();
    fresh = std::make_unique<ceres::Problem>(ProblemOptions());
    for (auto& [id, f] : factors_) {
      ceres::ResidualBlockId persistent = f->block;
      AddToProblem(fresh.get(), f.get());
      f->block = persistent;  // ids of the persistent problem stay valid
    }
    problem = fresh.get();
    report.build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  report.residual_blocks = problem->NumResidualBlocks();
  report.residuals = problem->NumResiduals();
  report.variables = static_cast<int>(NumFreeVariables());
  if (report.residual_blocks == 0 || report.variables == 0) {
    report.usable = true;
    report.message = "nothing to solve";
    return report;
  }
  ceres::Solver::Summary summary;
  ceres::Solve(options, problem, &summary);
  WrapYaws();

  report.usable = summary.IsSolutionUsable();
  report.iterations = static_cast<int>(summary.iterations.size()) - 1;
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.total_ms = 1e3 * summary.total_time_in_seconds + report.build_ms;
  report.jacobian_ms = 1e3 * summary.jacobian_evaluation_time_in_seconds;
  report.residual_ms = 1e3 * summary.residual_evaluation_time_in_seconds;
  report.linear_solver_ms = 1e3 * summary.linear_solver_time_in_seconds;
  report.message = summary.message;
  return report;
}

std::map<VariableKey, Matrix4> SlidingWindowGraph::MarginalCovariances(
    const std::vector<VariableKey>& keys) {
  std::map<VariableKey, Matrix4> out;
  std::vector<std::pair<const double*, const double*>> blocks;
  for (const VariableKey& k : keys) {
    if (!HasVariable(k)) return {};
    const Variable& v = Get(k);
    if (!v.constant && !problem_->HasParameterBlock(v.value.data())) return {};
    if (!v.constant) blocks.emplace_back(v.value.data(), v.value.data());
  }
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(co);
  if (!blocks.empty() && !covariance.Compute(blocks, problem_.get())) return {};
  for (const VariableKey& k : keys) {
    const Variable& v = Get(k);
    Eigen::Matrix<double, 4, 4, Eigen::RowMajor> c =
        Eigen::Matrix<double, 4, 4, Eigen::RowMajor>::Zero();
    if (!v.constant) covariance.GetCovarianceBlock(v.value.data(), v.value.data(), c.data());
    out[k] = c;
  }
  return out;
}

Eigen::MatrixXd SlidingWindowGraph::EvaluateJacobian(Eigen::VectorXd* residuals) {
  ceres::Problem::EvaluateOptions eo;
  for (auto& [k, v] : variables_) {
    if (!v->constant && problem_->HasParameterBlock(v->value.data())) {
      eo.parameter_blocks.push_back(v->value.data());
    }
  }
  ceres::CRSMatrix crs;
  std::vector<double> r;
  problem_->Evaluate(eo, nullptr, &r, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int i = crs.rows[row]; i < crs.rows[row + 1]; ++i) J(row, crs.cols[i]) = crs.values[i];
  }
  if (residuals != nullptr) *residuals = Eigen::Map<Eigen::VectorXd>(r.data(), r.size());
  return J;
}

}  // namespace swarmfuse
