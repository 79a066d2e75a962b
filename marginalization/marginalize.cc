#include "marginalization/marginalize.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "marginalization/fej_cost_function.h"
#include "marginalization/schur.h"

namespace swarmfuse::marginalization {
namespace {

struct VariableInfo {
  Vector4 value;
  bool constant = false;
  bool removed = false;
  std::optional<Vector4> first_estimate;  // kSchurFej only
};

[[noreturn]] void Inconsistent(const FactorView& f, const VariableKey& key, const char* what) {
  throw std::invalid_argument("factor " + std::to_string(f.id) + ": variable " + key.ToString() +
                              " " + what);
}

// Every variable the factors touch, checked for one value, one constness and
// at most one first estimate across all factors.
std::unordered_map<VariableKey, VariableInfo> CollectVariables(
    const std::vector<FactorView>& factors, const std::unordered_set<VariableKey>& removed,
    bool use_first_estimates) {
  std::unordered_map<VariableKey, VariableInfo> vars;
  for (const FactorView& f : factors) {
    const auto* fej_cost =
        use_first_estimates ? dynamic_cast<const FejCostFunction*>(f.cost) : nullptr;
    for (size_t i = 0; i < f.keys.size(); ++i) {
      const VariableKey& key = f.keys[i];
      const Vector4 value = Eigen::Map<const Vector4>(f.values[i]);
      const bool constant = f.IsConstant(i);
      auto [it, inserted] = vars.try_emplace(key);
      VariableInfo& v = it->second;
      if (inserted) {
        v.value = value;
        v.constant = constant;
        v.removed = removed.count(key) > 0;
      } else if (v.value != value) {
        Inconsistent(f, key, "has a different value in another factor");
      } else if (v.constant != constant) {
        Inconsistent(f, key, "is constant in one factor but not in another");
      }
      if (!use_first_estimates || constant) continue;
      std::optional<Vector4> fe;
      if (!f.linearization_points.empty()) fe = f.linearization_points[i];
      if (fej_cost != nullptr && fej_cost->fej_points()[i]) {
        if (fe && *fe != *fej_cost->fej_points()[i]) {
          Inconsistent(f, key, "has a linearization point that differs from its FEJ cost's");
        }
        fe = fej_cost->fej_points()[i];
      }
      if (!fe) continue;
      if (!fe->allFinite()) Inconsistent(f, key, "has a non-finite first estimate");
      if (v.first_estimate && *v.first_estimate != *fe) {
        Inconsistent(f, key, "has a different first estimate in another factor");
      }
      v.first_estimate = fe;
    }
  }
  return vars;
}

}  // namespace

void ValidateMarginalizationOptions(const MarginalizationOptions& options) {
  if (!(options.eigenvalue_threshold >= 0.0 && options.eigenvalue_threshold < 1.0)) {
    throw std::invalid_argument("marginalization eigenvalue_threshold must be in [0, 1), got " +
                                std::to_string(options.eigenvalue_threshold));
  }
}

MarginalizationTransaction Removal(const std::vector<VariableKey>& to_remove) {
  MarginalizationTransaction tx;
  std::unordered_set<VariableKey> seen;
  for (const VariableKey& k : to_remove) {
    if (seen.insert(k).second) tx.removed_variables.push_back(k);
  }
  return tx;
}

namespace {

// The prior on the kept variables. One whose columns of J₀ are at most
// `column_floor` gets no information: it is left out (and listed in the
// summary), so that the prior only touches what it must. None when no
// variable is left.
std::optional<MarginalPrior> PriorOnInformedKeys(const SquareRootInformation& sqrt_info,
                                                 const std::vector<VariableKey>& kept,
                                                 const std::vector<Vector4>& x_bar,
                                                 double column_floor,
                                                 MarginalizationSummary& summary) {
  MarginalPrior prior;
  std::vector<int> columns;
  for (size_t i = 0; i < kept.size(); ++i) {
    if (sqrt_info.J.middleCols<4>(4 * static_cast<int>(i)).norm() <= column_floor) {
      summary.pruned_keys.push_back(kept[i]);
      continue;
    }
    prior.keys.push_back(kept[i]);
    prior.x_bar.push_back(x_bar[i]);
    columns.push_back(4 * static_cast<int>(i));
  }
  if (prior.keys.empty()) return std::nullopt;
  prior.J0.resize(sqrt_info.J.rows(), 4 * static_cast<int>(columns.size()));
  for (size_t c = 0; c < columns.size(); ++c) {
    prior.J0.middleCols<4>(4 * static_cast<int>(c)) = sqrt_info.J.middleCols<4>(columns[c]);
  }
  prior.r0 = sqrt_info.r;
  return prior;
}

}  // namespace

MarginalizationTransaction Marginalize(const std::vector<FactorView>& factors,
                                       const std::vector<VariableKey>& to_remove,
                                       const MarginalizationOptions& options) {
  ValidateMarginalizationOptions(options);
  MarginalizationTransaction tx;
  std::unordered_set<VariableKey> removed;
  for (const VariableKey& k : to_remove) {
    if (removed.insert(k).second) tx.removed_variables.push_back(k);
  }
  for (const FactorView& f : factors) {
    ValidateFactorView(f);
    tx.removed_factors.push_back(f.id);
  }
  if (options.strategy == MarginalizationStrategy::kDrop) return tx;

  const bool fej = options.strategy == MarginalizationStrategy::kSchurFej;
  tx.fixes_first_estimates = fej;
  const std::unordered_map<VariableKey, VariableInfo> vars =
      CollectVariables(factors, removed, fej);

  // Removed states first (the Schur block), kept states after, oldest first.
  std::vector<VariableKey> ordering;
  for (const VariableKey& k : tx.removed_variables) {
    auto it = vars.find(k);
    if (it != vars.end() && !it->second.constant) ordering.push_back(k);
  }
  const int num_removed = static_cast<int>(ordering.size());
  std::vector<VariableKey> kept;
  std::unordered_map<VariableKey, Vector4> first_estimates;
  for (const auto& [key, v] : vars) {
    if (v.first_estimate) first_estimates.emplace(key, *v.first_estimate);
    if (!v.constant && !v.removed) kept.push_back(key);
  }
  std::sort(kept.begin(), kept.end());
  ordering.insert(ordering.end(), kept.begin(), kept.end());

  const NormalEquations ne = BuildNormalEquations(factors, ordering, first_estimates);
  const int dm = 4 * num_removed;
  const int dk = 4 * static_cast<int>(kept.size());
  MarginalizationSummary& summary = tx.summary;
  summary.removed_dim = dm;
  summary.kept_dim = dk;
  summary.cost = ne.cost;
  const SchurComplementResult schur = SchurComplement(ne.H, ne.b, dm, options.eigenvalue_threshold);
  summary.removed_rank = schur.marginalized_rank;
  if (dk == 0) return tx;

  // The system is in δ = x ⊟ x_cur. The prior is written around x̄ (the
  // first estimate under FEJ, else x_cur): with d = x_cur ⊟ x̄,
  // δ = (x ⊟ x̄) − d, so b̄ = b* − H*·d (basalt's marg_b −= marg_H·δ).
  std::vector<Vector4> x_bar(kept.size());
  Eigen::VectorXd d = Eigen::VectorXd::Zero(dk);
  for (size_t i = 0; i < kept.size(); ++i) {
    const VariableInfo& v = vars.at(kept[i]);
    x_bar[i] = v.first_estimate.value_or(v.value);
    d.segment<4>(4 * static_cast<int>(i)) = Pose4::Boxminus(v.value, x_bar[i]);
  }
  const Eigen::VectorXd b_bar = schur.b - schur.H * d;

  // H* ≤ H_kk, so H_kk's scale bounds the rounding noise of the cancellation.
  const double reference_scale = ne.H.bottomRightCorner(dk, dk).diagonal().maxCoeff();
  const SquareRootInformation sqrt_info =
      ComputeSquareRootInformation(schur.H, b_bar, options.eigenvalue_threshold, reference_scale);
  if (sqrt_info.J.rows() == 0) return tx;

  tx.prior = PriorOnInformedKeys(sqrt_info, kept, x_bar,
                                 options.eigenvalue_threshold * sqrt_info.J.norm(), summary);
  if (tx.prior) summary.prior_rank = static_cast<int>(tx.prior->J0.rows());
  return tx;
}

}  // namespace swarmfuse::marginalization
