#include "factors/vio_motion_factor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "factors/noise.h"

namespace swarmfuse {

void ValidateVioNoiseOptions(const VioNoiseOptions& o) {
  auto check = [](const char* field, double v, bool strictly_positive) {
    const bool ok = std::isfinite(v) && (strictly_positive ? v > 0.0 : v >= 0.0);
    if (!ok)
      throw std::invalid_argument(std::string("VioNoiseOptions.") + field + " must be " +
                                  (strictly_positive ? "> 0" : ">= 0") + " and finite, got " +
                                  std::to_string(v));
  };
  check("c_p", o.c_p, false);
  check("c_psi", o.c_psi, false);
  check("min_pos_sigma_m", o.min_pos_sigma_m, true);
  check("min_yaw_sigma_rad", o.min_yaw_sigma_rad, true);
}

Vector4 VioMotionSigmas(double distance_m, const VioNoiseOptions& o) {
  ValidateVioNoiseOptions(o);
  if (!(distance_m >= 0.0) || !std::isfinite(distance_m))
    throw std::invalid_argument("VIO distance travelled must be >= 0 and finite, got " +
                                std::to_string(distance_m));
  const double l = distance_m;
  const double sp = std::max(std::sqrt(o.c_p * l + 0.5 * o.c_psi * l * l), o.min_pos_sigma_m);
  const double sy = std::max(std::sqrt(o.c_psi * l), o.min_yaw_sigma_rad);
  return Vector4(sp, sp, sp, sy);
}

Matrix4 VioMotionSqrtInformation(double distance_m, const VioNoiseOptions& options) {
  return SqrtInformationFromSigmas<4>(VioMotionSigmas(distance_m, options), "VIO sigmas");
}

void ValidateVioMotionObservation(const VioMotionObservation& m) {
  if (!m.delta.ToVector().allFinite())
    throw std::invalid_argument("VioMotionObservation: delta has non-finite entries");
  if (!m.sqrt_information.allFinite())
    throw std::invalid_argument("VioMotionObservation: sqrt_information has non-finite entries");
}

VioMotionFactor::VioMotionFactor(const VioMotionObservation& observation)
    : m_(observation),
      cz_(std::cos(observation.delta.yaw())),
      sz_(std::sin(observation.delta.yaw())) {
  ValidateVioMotionObservation(m_);
}

bool VioMotionFactor::Evaluate(double const* const* parameters, double* residuals,
                               double** jacobians) const {
  const double* xa = parameters[0];
  const double* xb = parameters[1];
  const double ca = std::cos(xa[3]), sa = std::sin(xa[3]);
  const Eigen::Vector3d d(xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]);
  const Eigen::Vector3d q = internal::UnrotateYaw(ca, sa, d);
  const Eigen::Vector3d qz = q - m_.delta.p();
  Vector4 e;
  e.head<3>() = internal::UnrotateYaw(cz_, sz_, qz);
  e[3] = WrapAngle(xb[3] - xa[3] - m_.delta.yaw());
  const Matrix4& L = m_.sqrt_information;
  Eigen::Map<Vector4> r_out(residuals);
  r_out = L * e;
  if (jacobians == nullptr) return true;

  // L·[M; 0] with M = R(ψ_a + ψ_z)ᵀ = [[cm, sm, 0], [−sm, cm, 0], [0, 0, 1]].
  const double cm = ca * cz_ - sa * sz_, sm = sa * cz_ + ca * sz_;
  Eigen::Matrix<double, 4, 3> LM;
  LM.col(0) = cm * L.col(0) - sm * L.col(1);
  LM.col(1) = sm * L.col(0) + cm * L.col(1);
  LM.col(2) = L.col(2);
  using Jac = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
  if (jacobians[0] != nullptr) {
    Eigen::Map<Jac> J(jacobians[0]);
    J.leftCols<3>() = -LM;
    // R(ψ_z)ᵀ·(q_y, −q_x, 0).
    const double wx = cz_ * q[1] - sz_ * q[0], wy = -sz_ * q[1] - cz_ * q[0];
    J.col(3) = wx * L.col(0) + wy * L.col(1) - L.col(3);
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<Jac> J(jacobians[1]);
    J.leftCols<3>() = LM;
    J.col(3) = L.col(3);
  }
  return true;
}

Vector4 VioMotionFactor::Error(const Pose4& pose_a, const Pose4& pose_b) const {
  return (m_.delta.Inverse() * Between(pose_a, pose_b)).ToVector();
}

std::unique_ptr<ceres::AutoDiffCostFunction<VioMotionResidual, 4, 4, 4>> MakeVioMotionAutoDiff(
    const VioMotionObservation& observation) {
  return std::make_unique<ceres::AutoDiffCostFunction<VioMotionResidual, 4, 4, 4>>(
      new VioMotionResidual(observation));
}

std::unique_ptr<ceres::CostFunction> MakeVioMotionCost(const VioMotionObservation& observation,
                                                       JacobianMode mode) {
  if (mode == JacobianMode::kAutoDiff) return MakeVioMotionAutoDiff(observation);
  return std::make_unique<VioMotionFactor>(observation);
}

}  // namespace swarmfuse
