// The sliding-window factor graph: variables, factors, and the solve.
//
// Following fuse, variables, factors ("constraints") and the graph are
// separate concepts. The graph owns both, in stable storage keyed by
// VariableKey and FactorId; Ceres only ever sees pointers into that storage.
// The Ceres problem persists across solves and is edited incrementally, so a
// solve costs the optimization alone and is warm-started from the last one.
#ifndef SWARMFUSE_GRAPH_SLIDING_WINDOW_GRAPH_H_
#define SWARMFUSE_GRAPH_SLIDING_WINDOW_GRAPH_H_

#include <ceres/ceres.h>

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/keys.h"
#include "core/pose4.h"
#include "marginalization/linearize.h"

namespace swarmfuse {

// kMeasurementStack: ranges and detections between the same two variables in
// one block (factors/stacked_factor.h).
enum class FactorKind {
  kUwb = 0,
  kDetection,
  kVioMotion,
  kPosePrior,
  kMarginalPrior,
  kMeasurementStack,
  kCount
};
const char* ToString(FactorKind kind);

struct SolverOptions {
  enum class TrustRegion { kLevenbergMarquardt, kDogleg };
  TrustRegion trust_region = TrustRegion::kLevenbergMarquardt;
  int num_threads = 2;
  int max_iterations = 10;
  double max_time_s = 0.2;
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  // false rebuilds the Ceres problem on every solve (the original system's
  // behaviour, kept for benchmarking against it).
  bool reuse_problem = true;
};

// Parses "lm"/"levenberg_marquardt" or "dogleg"; throws std::invalid_argument.
SolverOptions::TrustRegion ParseTrustRegion(const std::string& name);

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
  const ceres::CostFunction* cost;
  const ceres::LossFunction* loss;  // may be null
  const std::vector<VariableKey>* keys;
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
  // Removes a variable and every factor attached to it.
  void RemoveVariable(const VariableKey& key);
  Pose4 Value(const VariableKey& key) const;
  const double* ValueData(const VariableKey& key) const;
  void SetValue(const VariableKey& key, const Pose4& value);
  void SetConstant(const VariableKey& key, bool constant);
  bool IsConstant(const VariableKey& key) const;
  std::vector<VariableKey> Variables() const;
  const std::set<FactorId>& FactorsOf(const VariableKey& key) const;

  // --- Factors ----------------------------------------------------------
  // Takes ownership of `cost` and `loss` (loss may be null). Every key must
  // exist and the cost's parameter blocks must all have size 4.
  FactorId AddFactor(FactorKind kind, std::unique_ptr<ceres::CostFunction> cost,
                     std::unique_ptr<ceres::LossFunction> loss, std::vector<VariableKey> keys);
  void RemoveFactor(FactorId id);
  // Replaces a factor's cost in place (same id, keys and loss), e.g. to wrap
  // it for first-estimate Jacobians. `f` receives the old cost.
  using CostTransform =
      std::function<std::unique_ptr<ceres::CostFunction>(std::unique_ptr<ceres::CostFunction>)>;
  void TransformCost(FactorId id, const CostTransform& f);
  // Replaces a factor's cost (same id, keys and loss) by one that may have a
  // different number of residuals, e.g. a stack grown by one measurement.
  void ReplaceCost(FactorId id, std::unique_ptr<ceres::CostFunction> cost);
  bool HasFactor(FactorId id) const;
  FactorInfo Factor(FactorId id) const;
  std::vector<FactorId> Factors() const;
  // Unwhitened-by-loss squared norm ½‖r‖² of one factor at the current values.
  double FactorCost(FactorId id, bool with_loss = false) const;
  // Residual vector of one factor at the current values (no loss).
  Eigen::VectorXd FactorResidual(FactorId id) const;

  // What the marginalizer needs of every factor touching any of `keys`, at
  // the current values (linearization points are left for the caller).
  std::vector<marginalization::FactorView> ViewsOfFactorsTouching(
      const std::vector<VariableKey>& keys) const;

  // --- Solve ------------------------------------------------------------
  SolveReport Solve(const SolverOptions& options);
  // Total cost ½Σρ(‖r‖²) at the current values, optionally restricted to factors.
  double TotalCost(const std::vector<FactorId>* subset = nullptr) const;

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
  };
  struct FactorRecord {
    FactorKind kind;
    std::unique_ptr<ceres::CostFunction> cost;
    std::unique_ptr<ceres::LossFunction> loss;
    std::vector<VariableKey> keys;
    ceres::ResidualBlockId block = nullptr;
  };

  Variable& Get(const VariableKey& key);
  const Variable& Get(const VariableKey& key) const;
  void AddToProblem(ceres::Problem* problem, FactorRecord* f);
  std::vector<double*> Blocks(const FactorRecord& f);
  void WrapYaws();

  static ceres::Problem::Options ProblemOptions();

  // unique_ptr keeps each value's address fixed while the maps change.
  std::map<VariableKey, std::unique_ptr<Variable>> variables_;
  std::map<FactorId, std::unique_ptr<FactorRecord>> factors_;
  std::array<size_t, static_cast<int>(FactorKind::kCount)> kind_count_{};
  FactorId next_factor_id_ = 1;
  std::unique_ptr<ceres::Problem> problem_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_GRAPH_SLIDING_WINDOW_GRAPH_H_
