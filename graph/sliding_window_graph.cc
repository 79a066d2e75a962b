#include "graph/sliding_window_graph.h"

#include <chrono>
#include <stdexcept>

#include "core/enum_names.h"
#include "marginalization/fej_cost_function.h"
#include "marginalization/marginal_prior.h"

namespace swarmfuse {

namespace {

constexpr EnumName<FactorKind> kKindNames[] = {{FactorKind::kUwb, "uwb"},
                                               {FactorKind::kDetection, "detection"},
                                               {FactorKind::kVioMotion, "vio_motion"},
                                               {FactorKind::kPosePrior, "pose_prior"},
                                               {FactorKind::kMarginalPrior, "marginal_prior"},
                                               {FactorKind::kMeasurementStack, "measurement_stack"},
                                               {FactorKind::kHeight, "height"},
                                               {FactorKind::kGeneric, "generic"}};

constexpr EnumName<SolverOptions::TrustRegion> kTrustRegionNames[] = {
    {SolverOptions::TrustRegion::kLevenbergMarquardt, "levenberg_marquardt"},
    {SolverOptions::TrustRegion::kDogleg, "dogleg"},
    {SolverOptions::TrustRegion::kLevenbergMarquardt, "lm"}};
constexpr EnumName<SolverOptions::SparseLibrary> kSparseLibraryNames[] = {
    {SolverOptions::SparseLibrary::kSuiteSparse, "suite_sparse"},
    {SolverOptions::SparseLibrary::kEigenSparse, "eigen_sparse"},
    {SolverOptions::SparseLibrary::kCxSparse, "cx_sparse"}};

}  // namespace

std::string ToString(FactorKind kind) { return EnumToName(kKindNames, kind); }

std::string TrustRegionName(SolverOptions::TrustRegion t) {
  return EnumToName(kTrustRegionNames, t);
}

SolverOptions::TrustRegion ParseTrustRegion(std::string_view name) {
  return ParseEnum(kTrustRegionNames, name, "trust region");
}

std::string SparseLibraryName(SolverOptions::SparseLibrary l) {
  return EnumToName(kSparseLibraryNames, l);
}

SolverOptions::SparseLibrary ParseSparseLibrary(std::string_view name) {
  return ParseEnum(kSparseLibraryNames, name, "sparse library");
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

const Vector4* SlidingWindowGraph::FirstEstimate(const VariableKey& key) const {
  const auto& fe = Get(key).first_estimate;
  return fe ? &*fe : nullptr;
}

size_t SlidingWindowGraph::NumFreeVariables() const {
  size_t n = 0;
  for (const auto& [k, v] : variables_) n += (!v->constant && !v->factors.empty());
  return n;
}

size_t SlidingWindowGraph::NumResiduals() const {
  size_t n = 0;
  for (const auto& [id, f] : factors_) n += f->cost()->num_residuals();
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
  f->block = problem->AddResidualBlock(f->layers.back().get(), f->loss.get(), blocks);
  for (const auto& k : f->keys) {
    if (Get(k).constant) problem->SetParameterBlockConstant(Get(k).value.data());
  }
}

SlidingWindowGraph::FactorRecord& SlidingWindowGraph::GetFactor(FactorId id) {
  auto it = factors_.find(id);
  if (it == factors_.end()) throw std::out_of_range("graph has no factor " + std::to_string(id));
  return *it->second;
}

const SlidingWindowGraph::FactorRecord& SlidingWindowGraph::GetFactor(FactorId id) const {
  auto it = factors_.find(id);
  if (it == factors_.end()) throw std::out_of_range("graph has no factor " + std::to_string(id));
  return *it->second;
}

FactorInfo SlidingWindowGraph::InfoOf(const FactorRecord& f) {
  return FactorInfo{f.kind,       f.cost(), f.layers.front().get(),
                    f.loss.get(), &f.keys,  &f.measurements};
}

std::vector<std::optional<Vector4>> SlidingWindowGraph::FirstEstimatesOf(
    const std::vector<VariableKey>& keys) const {
  std::vector<std::optional<Vector4>> out;
  out.reserve(keys.size());
  for (const auto& k : keys) out.push_back(Get(k).first_estimate);
  return out;
}

std::unique_ptr<ceres::CostFunction> SlidingWindowGraph::FejWrapper(
    const ceres::CostFunction& cost, const std::vector<VariableKey>& keys) const {
  bool any = false;
  for (const auto& k : keys) any = any || Get(k).first_estimate.has_value();
  if (!any) return nullptr;
  return std::make_unique<marginalization::FejCostFunction>(&cost, FirstEstimatesOf(keys));
}

void SlidingWindowGraph::IndexMeasurements(FactorId id,
                                           const std::vector<MeasurementId>& measurements) {
  for (MeasurementId m : measurements) {
    auto [it, inserted] = measurement_factor_.emplace(m, id);
    if (!inserted && it->second != id) {
      throw std::invalid_argument("measurement " + std::to_string(m) + " is already in factor " +
                                  std::to_string(it->second));
    }
  }
}

FactorId SlidingWindowGraph::AddFactor(FactorKind kind, std::unique_ptr<ceres::CostFunction> cost,
                                       std::unique_ptr<ceres::LossFunction> loss,
                                       std::vector<VariableKey> keys,
                                       std::vector<MeasurementId> measurements) {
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
  for (MeasurementId m : measurements) {
    if (measurement_factor_.count(m)) {
      throw std::invalid_argument("AddFactor: measurement " + std::to_string(m) +
                                  " is already in the graph");
    }
  }
  auto f = std::make_unique<FactorRecord>();
  f->kind = kind;
  f->layers.push_back(std::move(cost));
  if (kind != FactorKind::kMarginalPrior) {
    if (auto fej = FejWrapper(*f->layers.back(), keys)) f->layers.push_back(std::move(fej));
  }
  f->loss = std::move(loss);
  f->keys = std::move(keys);
  f->measurements = std::move(measurements);
  const FactorId id = next_factor_id_++;
  AddToProblem(problem_.get(), f.get());
  for (const auto& k : f->keys) Get(k).factors.insert(id);
  IndexMeasurements(id, f->measurements);
  ++kind_count_[static_cast<int>(kind)];
  factors_.emplace(id, std::move(f));
  return id;
}

void SlidingWindowGraph::RemoveFactor(FactorId id) {
  auto it = factors_.find(id);
  if (it == factors_.end()) throw std::out_of_range("graph has no factor " + std::to_string(id));
  FactorRecord& f = *it->second;
  for (const auto& listener : removal_listeners_) listener(id, InfoOf(f));
  problem_->RemoveResidualBlock(f.block);
  for (const auto& k : f.keys) {
    Variable& v = Get(k);
    v.factors.erase(id);
    // Ceres keeps orphaned blocks; drop them so they never enter a solve.
    if (v.factors.empty() && problem_->HasParameterBlock(v.value.data())) {
      problem_->RemoveParameterBlock(v.value.data());
    }
  }
  for (MeasurementId m : f.measurements) measurement_factor_.erase(m);
  --kind_count_[static_cast<int>(f.kind)];
  factors_.erase(it);
}

void SlidingWindowGraph::TransformCost(FactorId id, const CostTransform& f) {
  FactorRecord& rec = GetFactor(id);
  std::unique_ptr<ceres::CostFunction> next = f(*rec.cost());
  if (!next || next->num_residuals() != rec.cost()->num_residuals() ||
      next->parameter_block_sizes() != rec.cost()->parameter_block_sizes()) {
    throw std::logic_error("TransformCost must keep the residual and parameter block sizes");
  }
  problem_->RemoveResidualBlock(rec.block);
  rec.layers.push_back(std::move(next));
  AddToProblem(problem_.get(), &rec);
}

void SlidingWindowGraph::ReplaceCost(FactorId id, std::unique_ptr<ceres::CostFunction> cost,
                                     std::vector<MeasurementId> measurements) {
  FactorRecord& rec = GetFactor(id);
  if (!cost || cost->parameter_block_sizes() != rec.layers.front()->parameter_block_sizes()) {
    throw std::invalid_argument("ReplaceCost must keep the parameter blocks");
  }
  for (MeasurementId m : measurements) {
    auto it = measurement_factor_.find(m);
    if (it != measurement_factor_.end() && it->second != id) {
      throw std::invalid_argument("ReplaceCost: measurement " + std::to_string(m) +
                                  " is already in factor " + std::to_string(it->second));
    }
  }
  std::vector<std::unique_ptr<ceres::CostFunction>> layers;
  layers.push_back(std::move(cost));
  if (rec.kind != FactorKind::kMarginalPrior) {
    if (auto fej = FejWrapper(*layers.back(), rec.keys)) layers.push_back(std::move(fej));
  }
  problem_->RemoveResidualBlock(rec.block);
  rec.layers = std::move(layers);
  for (MeasurementId m : rec.measurements) measurement_factor_.erase(m);
  rec.measurements = std::move(measurements);
  IndexMeasurements(id, rec.measurements);
  AddToProblem(problem_.get(), &rec);
}

bool SlidingWindowGraph::HasFactor(FactorId id) const { return factors_.count(id) > 0; }

FactorInfo SlidingWindowGraph::Factor(FactorId id) const { return InfoOf(GetFactor(id)); }

std::vector<FactorId> SlidingWindowGraph::Factors() const {
  std::vector<FactorId> out;
  out.reserve(factors_.size());
  for (const auto& [id, f] : factors_) out.push_back(id);
  return out;
}

std::vector<FactorId> SlidingWindowGraph::FactorsBetween(const VariableKey& a,
                                                         const VariableKey& b) const {
  std::vector<FactorId> out;
  auto it = variables_.find(a);
  if (it == variables_.end() || !HasVariable(b)) return out;
  for (FactorId id : it->second->factors) {
    const auto& keys = factors_.at(id)->keys;
    if (keys.size() == 2 && ((keys[0] == a && keys[1] == b) || (keys[0] == b && keys[1] == a))) {
      out.push_back(id);
    }
  }
  return out;
}

std::optional<FactorId> SlidingWindowGraph::FactorOf(MeasurementId measurement) const {
  auto it = measurement_factor_.find(measurement);
  if (it == measurement_factor_.end()) return std::nullopt;
  return it->second;
}

void SlidingWindowGraph::OnFactorRemoved(FactorListener listener) {
  removal_listeners_.push_back(std::move(listener));
}

}  // namespace swarmfuse
