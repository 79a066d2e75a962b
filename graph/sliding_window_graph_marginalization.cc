// SlidingWindowGraph: what the marginalizer sees, and applying its result.
#include <stdexcept>

#include "graph/sliding_window_graph.h"
#include "marginalization/fej_cost_function.h"
#include "marginalization/marginal_prior.h"

namespace swarmfuse {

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
    v.cost = f.cost();
    v.loss = f.loss.get();
    v.keys = f.keys;
    for (const auto& k : v.keys) {
      v.values.push_back(Get(k).value.data());
      v.constant.push_back(Get(k).constant);
    }
    v.linearization_points = FirstEstimatesOf(v.keys);
    views.push_back(std::move(v));
  }
  return views;
}

std::vector<VariableKey> SlidingWindowGraph::RecordFirstEstimates(
    const marginalization::MarginalPrior& prior) {
  if (prior.x_bar.size() != prior.keys.size()) {
    throw std::invalid_argument("Apply: the prior's x_bar and keys differ in size");
  }
  std::vector<VariableKey> added;
  for (size_t i = 0; i < prior.keys.size(); ++i) {
    std::optional<Vector4>& fe = Get(prior.keys[i]).first_estimate;
    if (!fe) {
      fe = prior.x_bar[i];
      added.push_back(prior.keys[i]);
    } else if (*fe != prior.x_bar[i]) {
      throw std::logic_error("first estimate of " + prior.keys[i].ToString() +
                             " changed: Marginalize did not see it (set "
                             "FactorView::linearization_points or pass the FejCostFunction)");
    }
  }
  return added;
}

void SlidingWindowGraph::Apply(const marginalization::MarginalizationTransaction& tx) {
  for (FactorId f : tx.removed_factors) {
    if (HasFactor(f)) RemoveFactor(f);
  }
  for (const auto& k : tx.removed_variables) {
    if (HasVariable(k)) RemoveVariable(k);
  }
  if (!tx.prior) return;
  const FactorId prior = AddFactor(
      FactorKind::kMarginalPrior, std::make_unique<marginalization::MarginalPriorFactor>(*tx.prior),
      nullptr, tx.prior->keys);
  if (!tx.fixes_first_estimates) return;
  // Newly fixed first estimates: re-linearize their factors there.
  for (const auto& key : RecordFirstEstimates(*tx.prior)) {
    for (FactorId f : FactorsOf(key)) {
      if (f == prior) continue;
      const std::vector<VariableKey>& keys = GetFactor(f).keys;
      TransformCost(f, [&](const ceres::CostFunction& current) {
        return std::make_unique<marginalization::FejCostFunction>(&current, FirstEstimatesOf(keys));
      });
    }
  }
}

}  // namespace swarmfuse
