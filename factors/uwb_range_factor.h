// UWB two-way range between an antenna on drone i and one on drone j.
//
// Residual (1, unitless):
//   a_i^w = p_i + R(ψ_i)·a_i,   a_j^w = p_j + R(ψ_j)·a_j     antenna positions, m
//   d     = a_i^w − a_j^w,      n = ‖d‖                      predicted range, m
//   r     = (n − (d_meas − b_ij)) / σ
// a_i, a_j are lever arms in each body's yaw-aligned frame (roll and pitch are
// not estimated, so a tilted body makes an error of about ‖a‖·tilt). b_ij is
// a known range bias: E[d_meas] = n + b_ij.
//
// Jacobian, with u = d/n the unit line of sight and R' = dR/dψ:
//   ∂r/∂p_i = uᵀ/σ,   ∂r/∂ψ_i =  uᵀ·R'(ψ_i)·a_i / σ
//   ∂r/∂p_j = −uᵀ/σ,  ∂r/∂ψ_j = −uᵀ·R'(ψ_j)·a_j / σ
// When the antennas coincide (n < kCoincidentM) the norm has no gradient; we
// use the subgradient u = 0, which keeps r and J finite and lets the other
// factors move the drones apart. The autodiff twin takes the same branch.
//
// Parameter blocks: x_i, x_j, each [x, y, z, ψ] in m and rad.
#ifndef SWARMFUSE_FACTORS_UWB_RANGE_FACTOR_H_
#define SWARMFUSE_FACTORS_UWB_RANGE_FACTOR_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <memory>

#include "core/observations.h"
#include "core/pose4.h"
#include "factors/jacobian_mode.h"
#include "factors/loss.h"
#include "factors/scalar_math.h"

namespace swarmfuse {

// The factor takes a RangeObservation (core/observations.h): d_meas =
// range_m, σ = sigma_m, b_ij = bias_m, a_i = arm_i, a_j = arm_j.

// Throws std::invalid_argument unless range, bias and lever arms are finite
// and σ is positive and finite.
void ValidateRangeObservation(const RangeObservation& m);

// Below this antenna separation (m) the Jacobian uses the zero subgradient.
inline constexpr double kCoincidentM = 1e-9;

// ‖a_i^w − a_j^w‖, m.
double UwbPredictedRange(const Pose4& pose_i, const Pose4& pose_j,
                         const Eigen::Vector3d& antenna_i = Eigen::Vector3d::Zero(),
                         const Eigen::Vector3d& antenna_j = Eigen::Vector3d::Zero());

namespace internal {

// The residual r = (‖d‖ − d̃)/σ, d = p_i + R(ψ_i)a_i − p_j − R(ψ_j)a_j, and its
// 1×4 Jacobians (each may be null), given ai = R(ψ_i)a_i and aj = R(ψ_j)a_j:
// the one implementation behind UwbRangeFactor and measurement stacks.
// `long_only`: the loss applies only to a range longer than predicted (r < 0),
// the non-line-of-sight side; a shorter one stays quadratic. Both sides are
// r² to first order at r = 0, so the switch is smooth there.
inline void UwbRangeKernel(const double* xi, const double* xj, const Eigen::Vector3d& ai,
                           const Eigen::Vector3d& aj, double corrected_range, double inv_sigma,
                           double* r, double* Ji, double* Jj, const InlineLoss* loss = nullptr,
                           bool long_only = false) {
  // Scalars, not an Eigen vector: its vectorized squaredNorm reloaded two
  // scalar stores as one packet, a store-forwarding stall that was a fifth
  // of PairStackFactor::Evaluate.
  const double d0 = xi[0] + ai[0] - xj[0] - aj[0];
  const double d1 = xi[1] + ai[1] - xj[1] - aj[1];
  const double d2 = xi[2] + ai[2] - xj[2] - aj[2];
  const double sq = d0 * d0 + d1 * d1 + d2 * d2;
  const double n = std::sqrt(sq);
  r[0] = (n - corrected_range) * inv_sigma;
  // The in-block loss of a stack (RobustifyPairPart<1>, same arithmetic):
  // applied here, before the Jacobian is written, so it is not read back.
  double f = 1.0;
  bool scaled = false;
  double s, w, dw;
  if (loss && !(long_only && r[0] > 0.0) && PartWeights<1>(*loss, r, &s, &w, &dw)) {
    r[0] *= w;
    f = w + 2.0 * dw * s;
    scaled = true;
  }
  if (!Ji && !Jj) return;
  // g = u/σ; the zero subgradient when the antennas coincide.
  const double k = sq < kCoincidentM * kCoincidentM ? 0.0 : inv_sigma / n;
  const double g0 = d0 * k, g1 = d1 * k, g2 = d2 * k;
  // R'(ψ)·a = (−(R a)_y, (R a)_x, 0).
  // Computed whole, then stored: nothing stored is read back.
  double ji[4] = {g0, g1, g2, -g0 * ai[1] + g1 * ai[0]};
  double jj[4] = {-g0, -g1, -g2, g0 * aj[1] - g1 * aj[0]};
  if (scaled) {
    for (int c = 0; c < 4; ++c) {
      ji[c] *= f;
      jj[c] *= f;
    }
  }
  for (int c = 0; c < 4; ++c) {
    if (Ji) Ji[c] = ji[c];
    if (Jj) Jj[c] = jj[c];
  }
}

}  // namespace internal

class UwbRangeFactor : public ceres::SizedCostFunction<1, 4, 4> {
 public:
  explicit UwbRangeFactor(const RangeObservation& measurement);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // For gating: the predicted range (m) and the unwhitened error
  // n − (d_meas − b_ij) (m) at the given poses.
  double PredictedRange(const Pose4& pose_i, const Pose4& pose_j) const;
  double Error(const Pose4& pose_i, const Pose4& pose_j) const;

  const RangeObservation& measurement() const { return m_; }
  double corrected_range() const { return corrected_range_; }
  double inv_sigma() const { return inv_sigma_; }

 private:
  RangeObservation m_;
  double corrected_range_;  // d_meas − b_ij
  double inv_sigma_;
};

// Autodiff twin of UwbRangeFactor: same residual, same degenerate branch.
class UwbRangeResidual {
 public:
  explicit UwbRangeResidual(const RangeObservation& measurement);

  template <typename T>
  bool operator()(const T* x_i, const T* x_j, T* residual) const {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const Eigen::Matrix<T, 3, 1> ai = internal::RotateYaw(T(cos(x_i[3])), T(sin(x_i[3])), m_.arm_i);
    const Eigen::Matrix<T, 3, 1> aj = internal::RotateYaw(T(cos(x_j[3])), T(sin(x_j[3])), m_.arm_j);
    Eigen::Matrix<T, 3, 1> d;
    for (int k = 0; k < 3; ++k) d[k] = (x_i[k] + ai[k]) - (x_j[k] + aj[k]);
    const T sq = d.squaredNorm();
    const double sq0 = internal::ScalarPart(sq);
    // sqrt's derivative is infinite at 0: use the constant (zero-gradient) branch.
    const T n = sq0 < kCoincidentM * kCoincidentM ? T(std::sqrt(sq0)) : T(sqrt(sq));
    residual[0] = (n - corrected_range_) * inv_sigma_;
    return true;
  }

 private:
  RangeObservation m_;
  double corrected_range_;
  double inv_sigma_;
};

std::unique_ptr<ceres::AutoDiffCostFunction<UwbRangeResidual, 1, 4, 4>> MakeUwbRangeAutoDiff(
    const RangeObservation& measurement);

// Analytic UwbRangeFactor or its autodiff twin.
std::unique_ptr<ceres::CostFunction> MakeUwbRangeCost(const RangeObservation& measurement,
                                                      JacobianMode mode = JacobianMode::kAnalytic);

}  // namespace swarmfuse

#endif  // SWARMFUSE_FACTORS_UWB_RANGE_FACTOR_H_
