#include "factors/uwb_range_factor.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace swarmfuse {

void ValidateRangeObservation(const RangeObservation& m) {
  auto fail = [](const std::string& field, double v) {
    throw std::invalid_argument("RangeObservation." + field + " is invalid: " + std::to_string(v));
  };
  if (!std::isfinite(m.range_m)) fail("range_m", m.range_m);
  if (!(m.sigma_m > 0.0) || !std::isfinite(m.sigma_m)) fail("sigma_m (must be > 0)", m.sigma_m);
  if (!std::isfinite(m.bias_m)) fail("bias_m", m.bias_m);
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(m.arm_i[k])) fail("arm_i[" + std::to_string(k) + "]", m.arm_i[k]);
    if (!std::isfinite(m.arm_j[k])) fail("arm_j[" + std::to_string(k) + "]", m.arm_j[k]);
  }
}

double UwbPredictedRange(const Pose4& pose_i, const Pose4& pose_j, const Eigen::Vector3d& antenna_i,
                         const Eigen::Vector3d& antenna_j) {
  return (pose_i.TransformFrom(antenna_i) - pose_j.TransformFrom(antenna_j)).norm();
}

UwbRangeFactor::UwbRangeFactor(const RangeObservation& measurement) : m_(measurement) {
  ValidateRangeObservation(m_);
  corrected_range_ = m_.range_m - m_.bias_m;
  inv_sigma_ = 1.0 / m_.sigma_m;
}

bool UwbRangeFactor::Evaluate(double const* const* parameters, double* residuals,
                              double** jacobians) const {
  const double* xi = parameters[0];
  const double* xj = parameters[1];
  double ci, si, cj, sj;
  internal::CosSin(xi[3], &ci, &si);
  internal::CosSin(xj[3], &cj, &sj);
  const Eigen::Vector3d ai = internal::RotateYaw(ci, si, m_.arm_i);  // R(ψ_i)·a_i
  const Eigen::Vector3d aj = internal::RotateYaw(cj, sj, m_.arm_j);
  internal::UwbRangeKernel(xi, xj, ai, aj, corrected_range_, inv_sigma_, residuals,
                           jacobians ? jacobians[0] : nullptr, jacobians ? jacobians[1] : nullptr);
  return true;
}

double UwbRangeFactor::PredictedRange(const Pose4& pose_i, const Pose4& pose_j) const {
  return UwbPredictedRange(pose_i, pose_j, m_.arm_i, m_.arm_j);
}

double UwbRangeFactor::Error(const Pose4& pose_i, const Pose4& pose_j) const {
  return PredictedRange(pose_i, pose_j) - corrected_range_;
}

UwbRangeResidual::UwbRangeResidual(const RangeObservation& measurement) : m_(measurement) {
  ValidateRangeObservation(m_);
  corrected_range_ = m_.range_m - m_.bias_m;
  inv_sigma_ = 1.0 / m_.sigma_m;
}

std::unique_ptr<ceres::AutoDiffCostFunction<UwbRangeResidual, 1, 4, 4>> MakeUwbRangeAutoDiff(
    const RangeObservation& measurement) {
  return std::make_unique<ceres::AutoDiffCostFunction<UwbRangeResidual, 1, 4, 4>>(
      new UwbRangeResidual(measurement));
}

std::unique_ptr<ceres::CostFunction> MakeUwbRangeCost(const RangeObservation& measurement,
                                                      JacobianMode mode) {
  if (mode == JacobianMode::kAutoDiff) return MakeUwbRangeAutoDiff(measurement);
  return std::make_unique<UwbRangeFactor>(measurement);
}

}  // namespace swarmfuse
