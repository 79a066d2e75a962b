#include "marginalization/marginal_prior.h"

#include <stdexcept>
#include <string>
#include <unordered_set>

namespace swarmfuse::marginalization {

Eigen::VectorXd MarginalPrior::Residual(const Eigen::VectorXd& x) const {
  if (x.size() != dim()) throw std::invalid_argument("MarginalPrior::Residual: size mismatch");
  Eigen::VectorXd r = r0;
  for (size_t i = 0; i < keys.size(); ++i) {
    const int c = 4 * static_cast<int>(i);
    r.noalias() += J0.middleCols<4>(c) * Pose4::Boxminus(x.segment<4>(c), x_bar[i]);
  }
  return r;
}

void ValidateMarginalPrior(const MarginalPrior& prior) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("invalid marginal prior: " + what);
  };
  if (prior.keys.empty()) fail("no keys");
  if (prior.x_bar.size() != prior.keys.size()) fail("x_bar and keys differ in size");
  if (prior.J0.cols() != 4 * static_cast<Eigen::Index>(prior.keys.size()))
    fail("J0 has " + std::to_string(prior.J0.cols()) + " columns, expected 4 per key");
  if (prior.J0.rows() == 0) fail("J0 has no rows");
  if (prior.r0.size() != prior.J0.rows()) fail("r0 and J0 differ in rows");
  if (!prior.J0.allFinite() || !prior.r0.allFinite()) fail("non-finite J0 or r0");
  std::unordered_set<VariableKey> seen;
  for (size_t i = 0; i < prior.keys.size(); ++i) {
    if (!seen.insert(prior.keys[i]).second) fail("duplicate key " + prior.keys[i].ToString());
    if (!prior.x_bar[i].allFinite()) fail("non-finite x_bar of " + prior.keys[i].ToString());
  }
}

MarginalPriorFactor::MarginalPriorFactor(MarginalPrior prior) : prior_(std::move(prior)) {
  ValidateMarginalPrior(prior_);
  set_num_residuals(prior_.rank());
  mutable_parameter_block_sizes()->assign(prior_.keys.size(), 4);
}

bool MarginalPriorFactor::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;
  const int m = prior_.rank();
  Eigen::Map<Eigen::VectorXd> r(residuals, m);
  r = prior_.r0;
  for (size_t i = 0; i < prior_.keys.size(); ++i) {
    const auto J = prior_.J0.middleCols<4>(4 * static_cast<int>(i));
    r.noalias() += J * Pose4::Boxminus(Eigen::Map<const Vector4>(parameters[i]), prior_.x_bar[i]);
    // d(x ⊟ x̄)/dx is the identity in the additive tangent, wrap included.
    if (jacobians != nullptr && jacobians[i] != nullptr) {
      Eigen::Map<RowMajor>(jacobians[i], m, 4) = J;
    }
  }
  return true;
}

}  // namespace swarmfuse::marginalization
