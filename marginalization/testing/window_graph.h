// Test-only window: the real SlidingWindowGraph (graph/) with the
// conveniences of the marginalization tests. It marginalizes a keyframe the
// way the estimator does (views from the graph, Marginalize, graph.Apply)
// and can hand Marginalize the first estimates either way it understands.
#ifndef SWARMFUSE_MARGINALIZATION_TESTING_WINDOW_GRAPH_H_
#define SWARMFUSE_MARGINALIZATION_TESTING_WINDOW_GRAPH_H_

#include <ceres/ceres.h>

#include <map>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/keys.h"
#include "core/pose4.h"
#include "graph/sliding_window_graph.h"
#include "marginalization/fej_cost_function.h"
#include "marginalization/marginal_prior.h"
#include "marginalization/marginalize.h"

namespace swarmfuse::marginalization::testing {

class WindowGraph {
 public:
  // How first estimates reach Marginalize under kSchurFej: in the FEJ
  // wrapper the graph evaluates, or as FactorView::linearization_points
  // beside the unwrapped cost.
  enum class FejView { kWrappedCost, kLinearizationPoints };

  explicit WindowGraph(MarginalizationOptions options, FejView fej_view = FejView::kWrappedCost)
      : options_(options), fej_view_(fej_view) {}

  void AddVariable(const VariableKey& key, const Vector4& value, bool constant = false) {
    graph_.AddVariable(key, Pose4::FromVector(value), constant);
  }

  FactorId AddFactor(std::unique_ptr<ceres::CostFunction> cost, std::vector<VariableKey> keys,
                     std::unique_ptr<ceres::LossFunction> loss = nullptr) {
    const FactorKind kind = dynamic_cast<const MarginalPriorFactor*>(cost.get())
                                ? FactorKind::kMarginalPrior
                                : FactorKind::kGeneric;
    return graph_.AddFactor(kind, std::move(cost), std::move(loss), std::move(keys));
  }

  static ceres::Solver::Options TightOptions() {
    ceres::Solver::Options o;
    o.linear_solver_type = ceres::DENSE_QR;
    o.max_num_iterations = 50;
    o.function_tolerance = 1e-16;
    o.gradient_tolerance = 1e-16;
    o.parameter_tolerance = 1e-16;
    o.initial_trust_region_radius = 1e12;
    o.num_threads = 1;
    o.logging_type = ceres::SILENT;
    return o;
  }

  SolveReport Solve(const ceres::Solver::Options& options = TightOptions()) {
    return graph_.Solve(options);
  }

  std::vector<FactorView> ViewsTouching(const std::vector<VariableKey>& keys) const {
    std::vector<FactorView> views = graph_.ViewsOfFactorsTouching(keys);
    for (FactorView& v : views) {
      if (fej_view_ == FejView::kWrappedCost) {
        v.linearization_points.clear();
      } else {
        v.cost = graph_.Factor(v.id).base;
      }
    }
    return views;
  }

  MarginalizationTransaction MarginalizeKeyframe(KeyframeId kf) {
    std::vector<VariableKey> keys;
    for (const auto& k : graph_.Variables()) {
      if (k.keyframe == kf) keys.push_back(k);
    }
    return MarginalizeVariables(keys);
  }

  MarginalizationTransaction MarginalizeVariables(const std::vector<VariableKey>& keys) {
    MarginalizationTransaction tx = Marginalize(ViewsTouching(keys), keys, options_);
    graph_.Apply(tx);
    return tx;
  }

  // Dense Jacobian of the window as Ceres evaluates it (loss-corrected, FEJ
  // wrappers and prior included) over the non-constant variables in key order.
  Eigen::MatrixXd CeresJacobian(Eigen::VectorXd* residuals = nullptr) {
    return graph_.EvaluateJacobian(residuals);
  }

  std::map<VariableKey, Vector4> values() const {
    std::map<VariableKey, Vector4> out;
    for (const auto& k : graph_.Variables()) out[k] = graph_.Value(k).ToVector();
    return out;
  }
  std::unordered_map<VariableKey, Vector4> first_estimates() const {
    std::unordered_map<VariableKey, Vector4> out;
    for (const auto& k : graph_.Variables()) {
      if (const Vector4* fe = graph_.FirstEstimate(k)) out[k] = *fe;
    }
    return out;
  }
  size_t num_factors() const { return graph_.NumFactors(); }
  const MarginalPriorFactor* prior_factor() const {
    for (FactorId id : graph_.Factors()) {
      const FactorInfo info = graph_.Factor(id);
      if (info.kind == FactorKind::kMarginalPrior) {
        return static_cast<const MarginalPriorFactor*>(info.base);
      }
    }
    return nullptr;
  }
  const SlidingWindowGraph& graph() const { return graph_; }

 private:
  MarginalizationOptions options_;
  FejView fej_view_;
  SlidingWindowGraph graph_;
};

}  // namespace swarmfuse::marginalization::testing

#endif  // SWARMFUSE_MARGINALIZATION_TESTING_WINDOW_GRAPH_H_
