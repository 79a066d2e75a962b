#include "factors/height_factor.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace swarmfuse {

void ValidateHeightObservation(const HeightObservation& m) {
  auto fail = [](const std::string& field, double v) {
    throw std::invalid_argument("HeightObservation." + field + " is invalid: " + std::to_string(v));
  };
  if (!std::isfinite(m.height_m)) fail("height_m", m.height_m);
  if (!std::isfinite(m.floor_m)) fail("floor_m", m.floor_m);
  if (!(m.sigma_m > 0.0) || !std::isfinite(m.sigma_m)) fail("sigma_m (must be > 0)", m.sigma_m);
}

HeightFactor::HeightFactor(const HeightObservation& measurement) : m_(measurement) {
  ValidateHeightObservation(m_);
  floor_plus_height_ = m_.floor_m + m_.height_m;
  inv_sigma_ = 1.0 / m_.sigma_m;
}

bool HeightFactor::Evaluate(double const* const* parameters, double* residuals,
                            double** jacobians) const {
  internal::HeightKernel(parameters[0], floor_plus_height_, inv_sigma_, residuals,
                         jacobians ? jacobians[0] : nullptr);
  return true;
}

HeightResidual::HeightResidual(const HeightObservation& measurement) : m_(measurement) {
  ValidateHeightObservation(m_);
}

std::unique_ptr<ceres::AutoDiffCostFunction<HeightResidual, 1, 4>> MakeHeightAutoDiff(
    const HeightObservation& measurement) {
  return std::make_unique<ceres::AutoDiffCostFunction<HeightResidual, 1, 4>>(
      new HeightResidual(measurement));
}

std::unique_ptr<ceres::CostFunction> MakeHeightCost(const HeightObservation& measurement,
                                                    JacobianMode mode) {
  if (mode == JacobianMode::kAutoDiff) return MakeHeightAutoDiff(measurement);
  return std::make_unique<HeightFactor>(measurement);
}

}  // namespace swarmfuse
