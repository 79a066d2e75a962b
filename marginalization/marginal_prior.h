// The prior left behind by marginalization, in square-root form.
//
// Cost ½‖r₀ + J₀·(x ⊟ x̄)‖², with x the stacked kept variables and ⊟ the
// Pose4 tangent difference (Pose4::Boxminus, yaw wrapped to (−π, π]). The prior is affine in
// the additive tangent, so its Jacobian is J₀ wherever it is evaluated.
#ifndef SWARMFUSE_MARGINALIZATION_MARGINAL_PRIOR_H_
#define SWARMFUSE_MARGINALIZATION_MARGINAL_PRIOR_H_

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <vector>

#include "core/keys.h"
#include "core/pose4.h"

namespace swarmfuse::marginalization {

struct MarginalPrior {
  std::vector<VariableKey> keys;  // kept variables the prior touches, oldest first
  std::vector<Vector4> x_bar;     // linearization point of each key
  Eigen::MatrixXd J0;             // rank × 4·keys.size(), full row rank
  Eigen::VectorXd r0;             // rank

  int rank() const { return static_cast<int>(J0.rows()); }
  int dim() const { return static_cast<int>(J0.cols()); }
  // Information J₀ᵀJ₀ over the stacked keys.
  Eigen::MatrixXd Information() const { return J0.transpose() * J0; }
  // Residual r₀ + J₀·(x ⊟ x̄) at the stacked values (4 per key).
  Eigen::VectorXd Residual(const Eigen::VectorXd& x) const;
};

// Throws std::invalid_argument unless the sizes agree, keys are unique and
// every entry is finite.
void ValidateMarginalPrior(const MarginalPrior& prior);

// ceres::CostFunction with residual r₀ + J₀·(x ⊟ x̄): one 4-double parameter
// block per key, in prior.keys order, rank() residuals.
class MarginalPriorFactor final : public ceres::CostFunction {
 public:
  // Validates (see ValidateMarginalPrior) and throws on a bad prior.
  explicit MarginalPriorFactor(MarginalPrior prior);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const MarginalPrior& prior() const { return prior_; }
  const std::vector<VariableKey>& keys() const { return prior_.keys; }

 private:
  MarginalPrior prior_;
};

}  // namespace swarmfuse::marginalization

#endif  // SWARMFUSE_MARGINALIZATION_MARGINAL_PRIOR_H_
