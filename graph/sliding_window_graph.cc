#include "graph/sliding_window_graph.h"

#include <chrono>
#include <stdexcept>

namespace swarmfuse {

const char* ToString(FactorKind kind) {
  switch (kind) {
    case FactorKind::kUwb:
      return "uwb";
    case FactorKind::kDetection:
      return "detection";
    case FactorKind::kVioMotion:
      return "vio_motion";
    case FactorKind::kPosePrior:
      return "pose_prior";
    case FactorKind::kMarginalPrior:
      return "marginal_prior";
    case FactorKind::kMeasurementStack:
      return "measurement_stack";
    case FactorKind::kCount:
      break;
  }
  return "unknown";
}

SolverOptions::TrustRegion ParseTrustRegion(const std::string& name) {
  if (name == "lm" || name == "levenberg_marquardt") {
    return SolverOptions::TrustRegion::kLevenbergMarquardt;
  }
  if (name == "dogleg") return SolverOptions::TrustRegion::kDogleg;
  throw std::invalid_argument("unknown trust region '" + name +
                              "' (expected 'levenberg_marquardt' or 'dogleg')");
}

ceres::Problem::Options SlidingWindowGraph::ProblemOptions() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.enable_fast_removal = true;
  return o;
}

SlidingWindowGraph::SlidingWindowGraph()
    : problem_(std::make_unique<ceres::Problem>(ProblemOptions())) {}

SlidingWindowGraph::~SlidingWindowGraph() {
  // The problem refers to factors and variables: destroy it first.
  problem_.reset();
}

SlidingWindowGraph::Variable& SlidingWindowGraph::Get(const VariableKey& key) {
  auto it = variables_.find(key);
  if (it == variables_.end()) {
    throw std::out_of_range("graph has no variable " + key.ToString());
  }
  return *it->second;
}

const SlidingWindowGraph::Variable& SlidingWindowGraph::Get(const VariableKey& key) const {
  auto it = variables_.find(key);
  if (it == variables_.end()) {
    throw std::out_of_range("graph has no variable " + key.ToString());
  }
  return *it->second;
}

bool SlidingWindowGraph::HasVariable(const VariableKey& key) const {
  return variables_.count(key) > 0;
}

void SlidingWindowGraph::AddVariable(const VariableKey& key, const Pose4& initial, bool constant) {
  if (HasVariable(key)) {
    throw std::invalid_argument("variable " + key.ToString() + " already exists");
  }
  auto v = std::make_unique<Variable>();
  initial.ToArray(v->value.data());
  v->constant = constant;
  variables_.emplace(key, std::move(v));
}

void SlidingWindowGraph::RemoveVariable(const VariableKey& key) {
  Variable& v = Get(key);
  const std::set<FactorId> attached = v.factors;
  for (FactorId id : attached) RemoveFactor(id);
  if (problem_->HasParameterBlock(v.value.data())) {
    problem_->RemoveParameterBlock(v.value.data());
  }
  variables_.erase(key);
}

Pose4 SlidingWindowGraph::Value(const VariableKey& key) const {
  return Pose4::FromArray(Get(key).value.data());
}

const double* SlidingWindowGraph::ValueData(const VariableKey& key) const {
  return Get(key).value.data();
}

void SlidingWindowGraph::SetValue(const VariableKey& key, const Pose4& value) {
  value.ToArray(Get(key).value.data());
}

void SlidingWindowGraph::SetConstant(const VariableKey& key, bool constant) {
  Variable& v = Get(key);
  v.constant = constant;
  if (problem_->HasParameterBlock(v.value.data())) {
    if (constant) {
      problem_->SetParameterBlockConstant(v.value.data());
    } else {
      problem_->SetParameterBlockVariable(v.value.data());
    }
  }
}

bool SlidingWindowGraph::IsConstant(const VariableKey& key) const { return Get(key).constant; }

std::vector<VariableKey> SlidingWindowGraph::Variables() const {
  std::vector<VariableKey> out;
  out.reserve(variables_.size());
  for (const auto& [k, v] : variables_) out.push_back(k);
  return out;
}

const std::set<FactorId>& SlidingWindowGraph::FactorsOf(const VariableKey& key) const {
  return Get(key).factors;
}

size_t SlidingWindowGraph::NumFreeVariables() const {
  size_t n = 0;
  for (const auto& [k, v] : variables_) n += (!v->constant && !v->factors.empty());
  return n;
}

size_t SlidingWindowGraph::NumResiduals() const {
  size_t n = 0;
  for (const auto& [id, f] : factors_) n += f->cost->num_residuals();
  return n;
}

std::vector<double*> SlidingWindowGraph::Blocks(const FactorRecord& f) {
  std::vector<double*> blocks;
  blocks.reserve(f.keys.size());
  for (const auto& k : f.keys) blocks.push_back(Get(k).value.data());
  return blocks;
}

void SlidingWindowGraph::AddToProblem(ceres::Problem* problem, FactorRecord* f) {
  const std::vector<double*> blocks = Blocks(*f);
  f->block = problem->AddResidualBlock(f->cost.get(), f->loss.get(), blocks);
  for (const auto& k : f->keys) {
    if (Get(k).constant) problem->SetParameterBlockConstant(Get(k).value.data());
  }
}

FactorId SlidingWindowGraph::AddFactor(FactorKind kind, std::unique_ptr<ceres::CostFunction> cost,
                                       std::unique_ptr<ceres::LossFunction> loss,
                                       std::vector<VariableKey> keys) {
  if (!cost) throw std::invalid_argument("AddFactor: null cost function");
  const auto& sizes = cost->parameter_block_sizes();
  if (sizes.size() != keys.size()) {
    throw std::invalid_argument("AddFactor: cost has " + std::to_string(sizes.size()) +
                                " blocks but " + std::to_string(keys.size()) + " keys given");
  }
  for (size_t i = 0; i < keys.size(); ++i) {
    if (sizes[i] != 4) throw std::invalid_argument("AddFactor: parameter blocks must have size 4");
    Get(keys[i]);  // throws if missing
    for (size_t j = 0; j < i; ++j) {
      if (keys[i] == keys[j]) {
        throw std::invalid_argument("AddFactor: variable " + keys[i].ToString() + " given twice");
      }
    }
  }
  auto f = std::make_unique<FactorRecord>();
  f->kind = kind;
  f->cost = std::move(cost);
  f->loss = std::move(loss);
  f->keys = std::move(keys);
  const FactorId id = next_factor_id_++;
  AddToProblem(problem_.get(), f.get());
  for (const auto& k : f->keys) Get(k).factors.insert(id);
  ++kind_count_[static_cast<int>(kind)];
  factors_.emplace(id, std::move(f));
  return id;
}

void SlidingWindowGraph::RemoveFactor(FactorId id) {
  auto it = factors_.find(id);
  if (it == factors_.end()) throw std::out_of_range("graph has no factor " + std::to_string(id));
  FactorRecord& f = *it->second;
  problem_->RemoveResidualBlock(f.block);
  for (const auto& k : f.keys) {
    Variable& v = Get(k);
    v.factors.erase(id);
    // Ceres keeps orphaned blocks; drop them so they never enter a solve.
    if (v.factors.empty() && problem_->HasParameterBlock(v.value.data())) {
      problem_->RemoveParameterBlock(v.value.data());
    }
  }
  --kind_count_[static_cast<int>(f.kind)];
  factors_.erase(it);
}

void SlidingWindowGraph::TransformCost(FactorId id, const CostTransform& f) {
  auto it = factors_.find(id);
  if (it == factors_.end()) throw std::out_of_range("graph has no factor " + std::to_string(id));
  FactorRecord& rec = *it->second;
  problem_->RemoveResidualBlock(rec.block);
  const int residuals = rec.cost->num_residuals();
  const auto sizes = rec.cost->parameter_block_sizes();
  rec.cost = f(std::move(rec.cost));
  if (!rec.cost || rec.cost->num_residuals() != residuals ||
      rec.cost->parameter_block_sizes() != sizes) {
    throw std::logic_error("TransformCost must keep the residual and parameter block sizes");
  }
  AddToProblem(problem_.get(), &rec);
}

void SlidingWindowGraph::ReplaceCost(FactorId id, std::unique_ptr<ceres::CostFunction> cost) {
  auto it = factors_.find(id);
  if (it == factors_.end()) throw std::out_of_range("graph has no factor " + std::to_string(id));
  FactorRecord& rec = *it->second;
  if (!cost || cost->parameter_block_sizes() != rec.cost->parameter_block_sizes()) {
    throw std::invalid_argument("ReplaceCost must keep the parameter blocks");
  }
  problem_->RemoveResidualBlock(rec.block);
  rec.cost = std::move(cost);
  AddToProblem(problem_.get(), &rec);
}

bool SlidingWindowGraph::HasFactor(FactorId id) const { return factors_.count(id) > 0; }

FactorInfo SlidingWindowGraph::Factor(FactorId id) const {
  auto it = factors_.find(id);
  if (it == factors_.end()) throw std::out_of_range("graph has no factor " + std::to_string(id));
  const auto& f = *it->second;
  return FactorInfo{f.kind, f.cost.get(), f.loss.get(), &f.keys};
}

std::vector<FactorId> SlidingWindowGraph::Factors() const {
  std::vector<FactorId> out;
  out.reserve(factors_.size());
  for (const auto& [id, f] : factors_) out.push_back(id);
  return out;
}

std::vector<marginalization::FactorView> SlidingWindowGraph::ViewsOfFactorsTouching(
    const std::vector<VariableKey>& keys) const {
  std::set<FactorId> ids;
  for (const auto& k : keys) {
    for (FactorId f : Get(k).factors) ids.insert(f);
  }
  std::vector<marginalization::FactorView> views;
  views.reserve(ids.size());
  for (FactorId id : ids) {
    const FactorRecord& f = *factors_.at(id);
    marginalization::FactorView v;
    v.id = id;
    v.cost = f.cost.get();
    v.loss = f.loss.get();
    v.keys = f.keys;
    for (const auto& k : v.keys) {
      v.values.push_back(Get(k).value.data());
      v.constant.push_back(Get(k).constant);
    }
    views.push_back(std::move(v));
  }
  return views;
}

Eigen::VectorXd SlidingWindowGraph::FactorResidual(FactorId id) const {
  auto it = factors_.find(id);
  if (it == factors_.end()) throw std::out_of_range("graph has no factor " + std::to_string(id));
  const auto& f = *it->second;
  std::vector<const double*> blocks;
  for (const auto& k : f.keys) blocks.push_back(Get(k).value.data());
  Eigen::VectorXd r(f.cost->num_residuals());
  if (!f.cost->Evaluate(const_cast<double* const*>(blocks.data()), r.data(), nullptr)) {
    r.setConstant(std::numeric_limits<double>::infinity());
  }
  return r;
}

double SlidingWindowGraph::FactorCost(FactorId id, bool with_loss) const {
  const Eigen::VectorXd r = FactorResidual(id);
  const double s = r.squaredNorm();
  const auto* loss = factors_.at(id)->loss.get();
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

SolveReport SlidingWindowGraph::Solve(const SolverOptions& options) {
  SolveReport report;
  ceres::Problem* problem = problem_.get();
  std::unique_ptr<ceres::Problem> fresh;
  if (!options.reuse_problem) {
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

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  so.trust_region_strategy_type = options.trust_region == SolverOptions::TrustRegion::kDogleg
                                      ? ceres::DOGLEG
                                      : ceres::LEVENBERG_MARQUARDT;
  so.num_threads = options.num_threads;
  so.max_num_iterations = options.max_iterations;
  so.max_solver_time_in_seconds = options.max_time_s;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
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

}  // namespace swarmfuse
