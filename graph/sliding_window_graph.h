// The sliding-window factor graph: variables, factors, and the solve.
//
// Following fuse, variables, factors ("constraints") and the graph are
// separate concepts. The graph owns both, in stable storage keyed by
// VariableKey and FactorId; Ceres only ever sees pointers into that storage.
// The Ceres problem persists across solves and is edited incrementally, so a
// solve costs the optimization alone and is warm-started from the last one.
//
// The graph is the one source of truth of what the window holds: each
// factor carries its tag (FactorKind) and the handles of the measurements in
// it, so a user asks which measurements are in (FactorOf), which factors link
// two variables (FactorsBetween), and hears of removals (OnFactorRemoved)
// instead of mirroring them. First estimates live with the variables (as
// basalt keeps them in its state), and the graph itself wraps every factor
// on them for first-estimate Jacobians. A marginalization result from
// marginalization/ is applied by Apply, as fuse's Graph::update does.
#ifndef SWARMFUSE_GRAPH_SLIDING_WINDOW_GRAPH_H_
#define SWARMFUSE_GRAPH_SLIDING_WINDOW_GRAPH_H_

#include <ceres/ceres.h>

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/keys.h"
#include "core/pose4.h"
#include "marginalization/linearize.h"
#include "marginalization/marginalize.h"

namespace swarmfuse {

// A factor's tag. kMeasurementStack: ranges and detections between the same
// two variables in one block (factors/pair_stack_factor.h); kGeneric: any
// other cost (tests, extensions).
enum class FactorKind {
  kUwb = 0,
  kDetection,
  kVioMotion,
  kPosePrior,
  kMarginalPrior,
  kMeasurementStack,
  kHeight,  // a downward range sensor on one pose (factors/height_factor.h)
  kGeneric,
  kCount
};
std::string ToString(FactorKind kind);

struct SolverOptions {
  enum class TrustRegion { kLevenbergMarquardt, kDogleg };
  TrustRegion trust_region = TrustRegion::kLevenbergMarquardt;
  // The sparse Cholesky behind SPARSE_NORMAL_CHOLESKY.
  enum class SparseLibrary { kSuiteSparse, kEigenSparse, kCxSparse };
  SparseLibrary sparse_library = SparseLibrary::kSuiteSparse;
  int num_threads = 2;
  int max_iterations = 10;
  // Wall-clock limit per solve; 0: none. A solve it cuts depends on how busy
  // the machine is, so offline replay leaves it at 0 and only real-time nodes
  // set it (the solve is then bounded by max_iterations alone).
  double max_time_s = 0.0;
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  // A successful step that lowers the cost by less than this fraction of it
  // ends the solve (0: off). A window warm-started from the last solve is
  // near its minimum: on the benchmark windows the second step lowered the
  // cost by 0.5–3% of what the first did, and cost as much. Ceres' own
  // function_tolerance cannot say this: it rejects the step that meets it.
  // Measured on seeds used for nothing else (docs/experiments.md): RMSE
  // +1.57% on average; ×1.87 faster on the benchmark window (interleaved
  // pairs, docs/benchmarks.md).
  double early_stop_decrease = 0.01;
  // Ceres' Jacobi scaling of the Jacobian's columns before the linear solve.
  // The 4-DoF states (m, rad) are well scaled without it: same RMSE, and 5%
  // of the solve saved.
  bool jacobi_scaling = false;
  // false rebuilds the Ceres problem on every solve (the original system's
  // behaviour, kept for benchmarking against it).
  bool reuse_problem = true;
};

// "levenberg_marquardt" (alias "lm") or "dogleg", case-insensitive; throws
// std::invalid_argument naming the valid ones.
SolverOptions::TrustRegion ParseTrustRegion(std::string_view name);
std::string TrustRegionName(SolverOptions::TrustRegion trust_region);
// "suite_sparse", "eigen_sparse" or "cx_sparse", case-insensitive.
SolverOptions::SparseLibrary ParseSparseLibrary(std::string_view name);
std::string SparseLibraryName(SolverOptions::SparseLibrary library);

struct SolveReport {
  bool usable = false;  // Ceres returned a usable solution
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double total_ms = 0.0;
  double jacobian_ms = 0.0;
  double residual_ms = 0.0;
  double linear_solver_ms = 0.0;
  double build_ms = 0.0;  // problem construction, when rebuilt
  int residual_blocks = 0;
  int residuals = 0;
  int variables = 0;  // non-constant variables
  std::string message;
};

// A read-only view of one factor.
struct FactorInfo {
  FactorKind kind;
  // What Ceres evaluates: `base`, or a wrapper of it (first-estimate
  // Jacobians, TransformCost).
  const ceres::CostFunction* cost;
  const ceres::CostFunction* base;  // the cost as added
  const ceres::LossFunction* loss;  // may be null
  const std::vector<VariableKey>* keys;
  const std::vector<MeasurementId>* measurements;  // the measurements it holds
};

class SlidingWindowGraph {
 public:
  SlidingWindowGraph();
  ~SlidingWindowGraph();
  SlidingWindowGraph(const SlidingWindowGraph&) = delete;
  SlidingWindowGraph& operator=(const SlidingWindowGraph&) = delete;

  // --- Variables --------------------------------------------------------
  bool HasVariable(const VariableKey& key) const;
  // Adds a pose variable. Throws std::invalid_argument if it exists.
  void AddVariable(const VariableKey& key, const Pose4& initial, bool constant = false);
  // Removes a variable, its first estimate and every factor attached to it.
  void RemoveVariable(const VariableKey& key);
  Pose4 Value(const VariableKey& key) const;
  const double* ValueData(const VariableKey& key) const;
  void SetValue(const VariableKey& key, const Pose4& value);
  void SetConstant(const VariableKey& key, bool constant);
  bool IsConstant(const VariableKey& key) const;
  std::vector<VariableKey> Variables() const;
  const std::set<FactorId>& FactorsOf(const VariableKey& key) const;
  // The first estimate x̄ of a variable under a marginal prior (schur_fej):
  // every factor on it is linearized there. nullptr if it has none.
  const Vector4* FirstEstimate(const VariableKey& key) const;

  // --- Factors ----------------------------------------------------------
  // Takes ownership of `cost` and `loss` (loss may be null). Every key must
  // exist and the cost's parameter blocks must all have size 4. A
  // measurement may be held by one factor only. A factor on a variable with
  // a first estimate is wrapped for first-estimate Jacobians (marginal
  // priors excepted: they are affine).
  FactorId AddFactor(FactorKind kind, std::unique_ptr<ceres::CostFunction> cost,
                     std::unique_ptr<ceres::LossFunction> loss, std::vector<VariableKey> keys,
                     std::vector<MeasurementId> measurements = {});
  void RemoveFactor(FactorId id);
  // Replaces what Ceres evaluates for a factor by f(current), which may
  // refer to the current cost: the graph keeps it. The result must keep the
  // residual and parameter block sizes; it is checked before the factor
  // leaves the problem, so a bad transform (std::logic_error) changes nothing.
  using CostTransform =
      std::function<std::unique_ptr<ceres::CostFunction>(const ceres::CostFunction& current)>;
  void TransformCost(FactorId id, const CostTransform& f);
  // Replaces a factor's cost and measurements (same id, keys and loss) by a
  // cost that may have a different number of residuals, e.g. a stack grown
  // by one measurement. Wrapped for first estimates as AddFactor does.
  void ReplaceCost(FactorId id, std::unique_ptr<ceres::CostFunction> cost,
                   std::vector<MeasurementId> measurements);
  bool HasFactor(FactorId id) const;
  FactorInfo Factor(FactorId id) const;
  std::vector<FactorId> Factors() const;
  // Factors on exactly the variables a and b (either order), by id.
  std::vector<FactorId> FactorsBetween(const VariableKey& a, const VariableKey& b) const;
  // The factor holding a measurement, if it is in the graph.
  std::optional<FactorId> FactorOf(MeasurementId measurement) const;
  // `listener` is called with every factor just before it leaves the graph
  // (RemoveFactor, RemoveVariable or Apply), e.g. to forget its measurements.
  using FactorListener = std::function<void(FactorId, const FactorInfo&)>;
  void OnFactorRemoved(FactorListener listener);
  // Unwhitened-by-loss squared norm ½‖r‖² of one factor at the current values.
  double FactorCost(FactorId id, bool with_loss = false) const;
  // Residual vector of one factor at the current values (no loss).
  Eigen::VectorXd FactorResidual(FactorId id) const;

  // --- Marginalization --------------------------------------------------
  // What the marginalizer needs of every factor touching any of `keys`, at
  // the current values, with each variable's first estimate as its
  // linearization point.
  std::vector<marginalization::FactorView> ViewsOfFactorsTouching(
      const std::vector<VariableKey>& keys) const;
  // Applies a marginalization result, as fuse's Graph::update does: removes
  // its factors and variables and adds its prior as a MarginalPriorFactor.
  // When the transaction fixes first estimates (schur_fej), the prior's x̄
  // become the first estimates of its keys, and every factor on a key that
  // had none is re-linearized there from now on. std::logic_error when a key
  // that had one comes back with another (Marginalize did not see it).
  void Apply(const marginalization::MarginalizationTransaction& tx);

  // --- Solve ------------------------------------------------------------
  SolveReport Solve(const SolverOptions& options);
  // With any Ceres options (tests, studies); `reuse_problem` as in
  // SolverOptions.
  SolveReport Solve(const ceres::Solver::Options& options, bool reuse_problem = true);
  // The marginal covariance of each of `keys` ([x, y, z, ψ], the ⊞ tangent)
  // at the current values: the 4×4 blocks of (JᵀJ)⁻¹ over every free
  // variable, robust losses applied, as ceres::Covariance computes them
  // (sparse QR). Constant variables get a zero block. Empty when the window
  // is rank deficient (an unobservable direction) or a key is absent. Costs
  // about one factorization of the whole window.
  std::map<VariableKey, Matrix4> MarginalCovariances(const std::vector<VariableKey>& keys);
  // Total cost ½Σρ(‖r‖²) at the current values, optionally restricted to factors.
  double TotalCost(const std::vector<FactorId>* subset = nullptr) const;
  // Residuals and Jacobian of the whole graph as Ceres evaluates them (loss-
  // corrected, wrappers included); columns are the free variables with
  // factors, in key order, 4 each.
  Eigen::MatrixXd EvaluateJacobian(Eigen::VectorXd* residuals = nullptr);

  size_t NumVariables() const { return variables_.size(); }
  size_t NumFreeVariables() const;
  size_t NumFactors() const { return factors_.size(); }
  size_t NumFactors(FactorKind kind) const { return kind_count_[static_cast<int>(kind)]; }
  size_t NumResiduals() const;

 private:
  struct Variable {
    std::array<double, 4> value{};
    bool constant = false;
    std::set<FactorId> factors;
    std::optional<Vector4> first_estimate;
  };
  struct FactorRecord {
    FactorKind kind;
    // layers[0] is the cost as added; each further layer wraps the one
    // before it. Ceres evaluates the last.
    std::vector<std::unique_ptr<ceres::CostFunction>> layers;
    std::unique_ptr<ceres::LossFunction> loss;
    std::vector<VariableKey> keys;
    std::vector<MeasurementId> measurements;
    ceres::ResidualBlockId block = nullptr;
    const ceres::CostFunction* cost() const { return layers.back().get(); }
  };

  Variable& Get(const VariableKey& key);
  const Variable& Get(const VariableKey& key) const;
  FactorRecord& GetFactor(FactorId id);
  const FactorRecord& GetFactor(FactorId id) const;
  static FactorInfo InfoOf(const FactorRecord& f);
  void AddToProblem(ceres::Problem* problem, FactorRecord* f);
  std::vector<double*> Blocks(const FactorRecord& f);
  void WrapYaws();
  // The first estimate of every key (nullopt where none).
  std::vector<std::optional<Vector4>> FirstEstimatesOf(const std::vector<VariableKey>& keys) const;
  // A first-estimate wrapper of `cost` on `keys`, or nullptr without any.
  std::unique_ptr<ceres::CostFunction> FejWrapper(const ceres::CostFunction& cost,
                                                  const std::vector<VariableKey>& keys) const;
  void IndexMeasurements(FactorId id, const std::vector<MeasurementId>& measurements);
  // Takes x̄ of every prior key as its first estimate; returns the keys that
  // had none.
  std::vector<VariableKey> RecordFirstEstimates(const marginalization::MarginalPrior& prior);

  static ceres::Problem::Options ProblemOptions();

  // unique_ptr keeps each value's address fixed while the maps change.
  std::map<VariableKey, std::unique_ptr<Variable>> variables_;
  std::map<FactorId, std::unique_ptr<FactorRecord>> factors_;
  std::unordered_map<MeasurementId, FactorId> measurement_factor_;
  std::vector<FactorListener> removal_listeners_;
  std::array<size_t, static_cast<int>(FactorKind::kCount)> kind_count_{};
  FactorId next_factor_id_ = 1;
  std::unique_ptr<ceres::Problem> problem_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_GRAPH_SLIDING_WINDOW_GRAPH_H_
