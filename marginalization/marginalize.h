// Marginalizing the oldest keyframe out of the sliding window.
//
// The graph gathers every factor touching the variables to remove (the
// previous MarginalPriorFactor included) and calls Marginalize. The result is
// a transaction the graph applies: remove those variables and factors, add a
// MarginalPriorFactor built from `prior` on `prior->keys`. See
// docs/marginalization.md for the math and the FEJ contract.
#ifndef SWARMFUSE_MARGINALIZATION_MARGINALIZE_H_
#define SWARMFUSE_MARGINALIZATION_MARGINALIZE_H_

#include <optional>
#include <vector>

#include "core/keys.h"
#include "marginalization/linearize.h"
#include "marginalization/marginal_prior.h"
#include "marginalization/strategy.h"

namespace swarmfuse::marginalization {

struct MarginalizationOptions {
  MarginalizationStrategy strategy = MarginalizationStrategy::kSchur;
  // Eigenvalues below this fraction of the largest are treated as zero, both
  // in H_mm⁺ and in the square root of the prior. In [0, 1).
  double eigenvalue_threshold = 1e-8;
};

// Throws std::invalid_argument naming the field on bad options.
void ValidateMarginalizationOptions(const MarginalizationOptions& options);

// Diagnostics for logs; nothing in here is needed to apply the transaction.
struct MarginalizationSummary {
  int removed_dim = 0;   // state dimensions eliminated
  int removed_rank = 0;  // of H_mm after thresholding; < removed_dim: partly unobserved
  int kept_dim = 0;      // dimensions of the kept variables the factors touch
  int prior_rank = 0;    // rows of J₀, 0 without a prior
  double cost = 0.0;     // Σ ½ρ of the factors at the linearization point
  std::vector<VariableKey> pruned_keys;  // touched, but left without information
};

struct MarginalizationTransaction {
  std::vector<VariableKey> removed_variables;  // to_remove, deduplicated, in order
  std::vector<FactorId> removed_factors;       // every factor given, in order
  // To add as a MarginalPriorFactor on prior->keys. nullopt under kDrop or when
  // nothing is left to remember (e.g. only gauge directions were observed).
  // Under kSchurFej, prior->x_bar[i] is the first estimate of prior->keys[i]:
  // the graph must linearize every factor on that key there from now on.
  std::optional<MarginalPrior> prior;
  // Set under kSchurFej: prior->x_bar are first estimates (see above).
  bool fixes_first_estimates = false;
  MarginalizationSummary summary;
};

// The transaction that only removes `to_remove` (their factors go with them):
// the oldest keyframe under kDrop, or when nothing touches it.
MarginalizationTransaction Removal(const std::vector<VariableKey>& to_remove);

// Marginalizes `to_remove` out of `factors`, linearized at their values (and,
// under kSchurFej, with Jacobians at each variable's first estimate, taken from
// FactorView::linearization_points or a FejCostFunction cost). Kept variables
// are those non-constant keys of `factors` not in `to_remove`; only those the
// result actually informs end up in the prior.
//
// Throws std::invalid_argument on inconsistent views (bad sizes, one key with
// two values or two first estimates, constant in one factor but not another)
// and std::runtime_error when a factor fails to evaluate.
MarginalizationTransaction Marginalize(const std::vector<FactorView>& factors,
                                       const std::vector<VariableKey>& to_remove,
                                       const MarginalizationOptions& options = {});

}  // namespace swarmfuse::marginalization

#endif  // SWARMFUSE_MARGINALIZATION_MARGINALIZE_H_
