// A downward range sensor on drone i: its height above the floor.
//
// Residual (1, unitless):
//   r = (z_i − f − h_meas) / σ
// z_i is the z of drone i's pose [x, y, z, ψ] in the estimating drone's VIO
// frame, f the floor's height in that frame (a known constant here: the
// estimator measures it from its own height samples), h_meas the sensor's
// range. The sensor looks straight down; roll and pitch are not estimated,
// so a tilt θ makes an error of about h·(1/cos θ − 1) (0.4% at 5°). Obstacle
// tops and clutter below the drone read short: use a robust loss.
//
// Jacobian: ∂r/∂x = (0, 0, 1/σ, 0).
//
// Parameter block: x_i = [x, y, z, ψ] in m and rad.
#ifndef SWARMFUSE_FACTORS_HEIGHT_FACTOR_H_
#define SWARMFUSE_FACTORS_HEIGHT_FACTOR_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>

#include <memory>

#include "core/observations.h"
#include "factors/jacobian_mode.h"

namespace swarmfuse {

// Throws std::invalid_argument unless height and floor are finite and σ is
// positive and finite.
void ValidateHeightObservation(const HeightObservation& m);

namespace internal {

// r = (z − f − h)/σ and its 1×4 Jacobian (may be null): the one
// implementation behind HeightFactor.
inline void HeightKernel(const double* x, double floor_plus_height, double inv_sigma, double* r,
                         double* J) {
  r[0] = (x[2] - floor_plus_height) * inv_sigma;
  if (!J) return;
  J[0] = 0.0;
  J[1] = 0.0;
  J[2] = inv_sigma;
  J[3] = 0.0;
}

}  // namespace internal

class HeightFactor : public ceres::SizedCostFunction<1, 4> {
 public:
  explicit HeightFactor(const HeightObservation& measurement);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // For gating: the unwhitened error z − f − h_meas (m) at pose z.
  double Error(double z) const { return z - floor_plus_height_; }

  const HeightObservation& measurement() const { return m_; }

 private:
  HeightObservation m_;
  double floor_plus_height_;  // f + h_meas
  double inv_sigma_;
};

// Autodiff twin of HeightFactor.
class HeightResidual {
 public:
  explicit HeightResidual(const HeightObservation& measurement);

  template <typename T>
  bool operator()(const T* x, T* residual) const {
    residual[0] = (x[2] - T(m_.floor_m) - T(m_.height_m)) * T(1.0 / m_.sigma_m);
    return true;
  }

 private:
  HeightObservation m_;
};

std::unique_ptr<ceres::AutoDiffCostFunction<HeightResidual, 1, 4>> MakeHeightAutoDiff(
    const HeightObservation& measurement);

// Analytic HeightFactor or its autodiff twin.
std::unique_ptr<ceres::CostFunction> MakeHeightCost(const HeightObservation& measurement,
                                                    JacobianMode mode = JacobianMode::kAnalytic);

}  // namespace swarmfuse

#endif  // SWARMFUSE_FACTORS_HEIGHT_FACTOR_H_
