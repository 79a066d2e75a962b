// One drone's own VIO relative motion between two consecutive keyframes.
//
// Residual (4, unitless):
//   E = z_δ⁻¹·(P_a⁻¹·P_b)                          the motion z_δ fails to explain
//   e = ⊟E = [R(ψ_z)ᵀ·(R(ψ_a)ᵀ·(p_b − p_a) − p_z),  wrap(ψ_b − ψ_a − ψ_z)]   m, rad
//   r = L·e,  LᵀL = Σ⁻¹
// z_δ = (p_z, ψ_z) is the VIO motion expressed in keyframe a, the same
// quantity as Between(P_a, P_b).
//
// Jacobian, with q = R(ψ_a)ᵀ·(p_b − p_a) and M = R(ψ_z)ᵀ·R(ψ_a)ᵀ:
//   ∂e/∂x_a = [[−M, R(ψ_z)ᵀ·(q_y, −q_x, 0)ᵀ], [0, 0, 0, −1]]
//   ∂e/∂x_b = [[ M, 0],                         [0, 0, 0,  1]]
// and J = L·∂e.
//
// Noise: VIO drift is a random walk in distance travelled ℓ (m). Over one
// keyframe interval
//   σ_p² = c_p·ℓ + ½·c_ψ·ℓ²   (per axis; the second term is the position
//                              error of a yaw error accumulated along ℓ)
//   σ_ψ² = c_ψ·ℓ
// floored by min_pos_sigma_m and min_yaw_sigma_rad so a hovering drone
// (ℓ ≈ 0) keeps a finite weight.
//
// Parameter blocks: x_a (earlier keyframe), x_b (later), each [x, y, z, ψ].
#ifndef SWARMFUSE_FACTORS_VIO_MOTION_FACTOR_H_
#define SWARMFUSE_FACTORS_VIO_MOTION_FACTOR_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>

#include <memory>

#include "core/observations.h"
#include "core/pose4.h"
#include "factors/jacobian_mode.h"
#include "factors/scalar_math.h"

namespace swarmfuse {

// Defaults: accumulated over a 50 m flight, σ_p = √(c_p·50) = 0.5 m (1% of
// distance) and σ_ψ = √(c_ψ·60) = 0.77° after 60 m (one minute at 1 m/s,
// within the 0.5–1°/min of a good VIO). Floors: 5 mm and 0.1° per keyframe.
struct VioNoiseOptions {
  double c_p = 0.005;                   // position variance per metre, m²/m
  double c_psi = 3e-6;                  // yaw variance per metre, rad²/m
  double min_pos_sigma_m = 0.005;       // floor on σ_p, m
  double min_yaw_sigma_rad = 1.745e-3;  // floor on σ_ψ, rad (0.1°)
};

// Throws std::invalid_argument naming the field unless c_p, c_ψ ≥ 0 and the
// floors are > 0, all finite.
void ValidateVioNoiseOptions(const VioNoiseOptions& options);

// [σ_p, σ_p, σ_p, σ_ψ] for a keyframe interval of distance_m (m, ≥ 0).
Vector4 VioMotionSigmas(double distance_m, const VioNoiseOptions& options);
// diag(1/σ): the L of VioMotionFactor for that distance.
Matrix4 VioMotionSqrtInformation(double distance_m, const VioNoiseOptions& options);

// The factor takes a VioMotionObservation (core/observations.h): z_δ =
// delta, L = sqrt_information. Throws std::invalid_argument on a non-finite
// delta or sqrt-information.
void ValidateVioMotionObservation(const VioMotionObservation& m);

class VioMotionFactor : public ceres::SizedCostFunction<4, 4, 4> {
 public:
  explicit VioMotionFactor(const VioMotionObservation& observation);
  VioMotionFactor(const Pose4& delta, const Matrix4& sqrt_information)
      : VioMotionFactor(VioMotionObservation{delta, sqrt_information}) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // Unwhitened error e = ⊟(z_δ⁻¹·P_a⁻¹·P_b), m and rad.
  Vector4 Error(const Pose4& pose_a, const Pose4& pose_b) const;

  const VioMotionObservation& observation() const { return m_; }

 private:
  VioMotionObservation m_;
  double cz_, sz_;  // cos, sin of ψ_z
};

class VioMotionResidual {
 public:
  explicit VioMotionResidual(const VioMotionObservation& observation) : m_(observation) {
    ValidateVioMotionObservation(m_);
  }

  template <typename T>
  bool operator()(const T* x_a, const T* x_b, T* residual) const {
    using std::cos;
    using std::sin;
    const Eigen::Matrix<T, 3, 1> d(x_b[0] - x_a[0], x_b[1] - x_a[1], x_b[2] - x_a[2]);
    const Eigen::Matrix<T, 3, 1> q = internal::UnrotateYaw(T(cos(x_a[3])), T(sin(x_a[3])), d);
    const double yz = m_.delta.yaw();
    Eigen::Matrix<T, 4, 1> e;
    e.template head<3>() = internal::UnrotateYaw(
        T(std::cos(yz)), T(std::sin(yz)), Eigen::Matrix<T, 3, 1>(q - m_.delta.p().cast<T>()));
    e[3] = internal::WrapYaw(T(x_b[3] - x_a[3] - yz));
    Eigen::Map<Eigen::Matrix<T, 4, 1>> r_out(residual);
    r_out = m_.sqrt_information.cast<T>() * e;
    return true;
  }

 private:
  VioMotionObservation m_;
};

std::unique_ptr<ceres::AutoDiffCostFunction<VioMotionResidual, 4, 4, 4>> MakeVioMotionAutoDiff(
    const VioMotionObservation& observation);

std::unique_ptr<ceres::CostFunction> MakeVioMotionCost(const VioMotionObservation& observation,
                                                       JacobianMode mode = JacobianMode::kAnalytic);

}  // namespace swarmfuse

#endif  // SWARMFUSE_FACTORS_VIO_MOTION_FACTOR_H_
