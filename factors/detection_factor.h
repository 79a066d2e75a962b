// Visual detection: drone i sees drone j at a 3D position z in its own
// yaw-aligned body frame (z up, x along the heading).
//
// Residual (3, unitless):
//   h = R(ψ_i)ᵀ·(p_j − (p_i + R(ψ_i)·o)) − z = R(ψ_i)ᵀ·(p_j − p_i) − o − z   m
//   r = L·h,   LᵀL = Σ⁻¹ (L upper triangular; Σ in m²)
// o is the sensor offset in the same yaw-aligned frame (camera position
// relative to the body origin, roll/pitch already applied by the caller).
//
// Jacobian, with q = R(ψ_i)ᵀ·(p_j − p_i) and R' = dR/dψ:
//   ∂h/∂p_i = −R(ψ_i)ᵀ,  ∂h/∂ψ_i = R'(ψ_i)ᵀ·(p_j − p_i) = (q_y, −q_x, 0)
//   ∂h/∂p_j =  R(ψ_i)ᵀ,  ∂h/∂ψ_j = 0
// and J = L·∂h.
//
// Noise. A detector measures bearing well and depth poorly, so Σ is long
// along the line of sight u = z/‖z‖:
//   Σ = σ_d²·u·uᵀ + (‖z‖·σ_b)²·(I − u·uᵀ),
// with σ_d in m (growing with range, see DetectionNoiseOptions) and σ_b in rad.
//
// Parameter blocks: x_i (observer), x_j (target), each [x, y, z, ψ].
#ifndef SWARMFUSE_FACTORS_DETECTION_FACTOR_H_
#define SWARMFUSE_FACTORS_DETECTION_FACTOR_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <memory>

#include "core/observations.h"
#include "core/pose4.h"
#include "factors/jacobian_mode.h"
#include "factors/scalar_math.h"

namespace swarmfuse {

// Σ = σ_d²·uuᵀ + (‖p‖·σ_b)²·(I − uuᵀ), u = p/‖p‖, for a point p (m) in the
// observer's frame. At ‖p‖ < 1e-9 m the bearing is undefined and Σ = σ_d²·I.
// Throws std::invalid_argument unless p is finite and both sigmas are
// positive and finite.
Eigen::Matrix3d DetectionCovariance(const Eigen::Vector3d& p_in_frame, double sigma_depth_m,
                                    double sigma_bearing_rad);

// Range-dependent detection noise. Depth σ of a stereo or learned depth
// estimate grows with range; the quadratic term models stereo triangulation
// (σ_z ≈ z²·σ_disparity/(f·b)). Defaults: 5 cm at contact, 14 cm at 3 m,
// 30 cm at 5 m, and a bearing σ of 0.01 rad (≈ 4 px at f = 400 px).
struct DetectionNoiseOptions {
  double depth_sigma_base_m = 0.05;  // σ_d at zero range, m
  double depth_sigma_per_m2 = 0.01;  // added σ_d per m² of range, 1/m
  double bearing_sigma_rad = 0.01;   // σ_b, rad
};

// σ_d(r) = depth_sigma_base_m + depth_sigma_per_m2·r², m.
double DetectionDepthSigma(double range_m, const DetectionNoiseOptions& options);
// DetectionCovariance with σ_d(‖p‖) and σ_b from the options.
Eigen::Matrix3d DetectionCovariance(const Eigen::Vector3d& p_in_frame,
                                    const DetectionNoiseOptions& options);

// R(ψ_i)ᵀ·(p_j − p_i) − o: where drone i should see drone j, m.
Eigen::Vector3d PredictDetection(const Pose4& pose_i, const Pose4& pose_j,
                                 const Eigen::Vector3d& sensor_offset = Eigen::Vector3d::Zero());

// The measurement and whitening shared by the analytic and autodiff forms.
namespace internal {

// r = L·(R(ψ_i)ᵀ(p_j − p_i) − t) and its 3×4 row-major Jacobians (each may be
// null), given c = cos ψ_i, s = sin ψ_i: the one implementation behind
// DetectionFactor and measurement stacks.
inline void DetectionKernel(const double* xi, const double* xj, double c, double s,
                            const Eigen::Matrix3d& L, const Eigen::Vector3d& t, double* r,
                            double* Ji, double* Jj) {
  const Eigen::Vector3d d(xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]);
  const Eigen::Vector3d q = UnrotateYaw(c, s, d);  // R(ψ_i)ᵀ·(p_j − p_i)
  Eigen::Map<Eigen::Vector3d> out(r);
  out = L * (q - t);
  if (!Ji && !Jj) return;
  // L·R(ψ_i)ᵀ, built column by column: R(ψ)ᵀ = [[c, s, 0], [−s, c, 0], [0, 0, 1]].
  Eigen::Matrix3d LRt;
  LRt.col(0) = c * L.col(0) - s * L.col(1);
  LRt.col(1) = s * L.col(0) + c * L.col(1);
  LRt.col(2) = L.col(2);
  using Jac = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;
  if (Ji) {
    Eigen::Map<Jac> J(Ji);
    J.leftCols<3>() = -LRt;
    J.col(3) = q[1] * L.col(0) - q[0] * L.col(1);
  }
  if (Jj) {
    Eigen::Map<Jac> J(Jj);
    J.leftCols<3>() = LRt;
    J.col(3).setZero();
  }
}

}  // namespace internal

// The factor takes a DetectionObservation (core/observations.h): z, its
// covariance Σ and the sensor offset o; the observation's target_delta must
// already be applied to z (z at the target pose's time).

// L (1/m, upper triangular) with LᵀL = Σ⁻¹. Throws std::invalid_argument on a
// non-finite z or offset, or a covariance that is not symmetric positive
// definite.
Eigen::Matrix3d DetectionSqrtInformation(const DetectionObservation& m);

// A DetectionObservation with only z, Σ and o set.
DetectionObservation MakeDetectionObservation(
    const Eigen::Vector3d& z, const Eigen::Matrix3d& covariance,
    const Eigen::Vector3d& sensor_offset = Eigen::Vector3d::Zero());

class DetectionFactor : public ceres::SizedCostFunction<3, 4, 4> {
 public:
  explicit DetectionFactor(const DetectionObservation& observation);
  DetectionFactor(const Eigen::Vector3d& z, const Eigen::Matrix3d& covariance,
                  const Eigen::Vector3d& sensor_offset = Eigen::Vector3d::Zero())
      : DetectionFactor(MakeDetectionObservation(z, covariance, sensor_offset)) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // For gating: predicted z (m), error h (m), and hᵀΣ⁻¹h, which is χ² with
  // 3 DoF under the model (95%: 7.81, 99%: 11.34).
  Eigen::Vector3d Predicted(const Pose4& pose_i, const Pose4& pose_j) const;
  Eigen::Vector3d Error(const Pose4& pose_i, const Pose4& pose_j) const;
  double SquaredMahalanobis(const Pose4& pose_i, const Pose4& pose_j) const;

  const DetectionObservation& observation() const { return m_; }
  const Eigen::Matrix3d& sqrt_information() const { return sqrt_information_; }

 private:
  DetectionObservation m_;
  Eigen::Matrix3d sqrt_information_;  // L
  Eigen::Vector3d target_;            // z + o
};

class DetectionResidual {
 public:
  explicit DetectionResidual(const DetectionObservation& observation)
      : m_(observation), sqrt_information_(DetectionSqrtInformation(observation)) {}

  template <typename T>
  bool operator()(const T* x_i, const T* x_j, T* residual) const {
    using std::cos;
    using std::sin;
    const Eigen::Matrix<T, 3, 1> d(x_j[0] - x_i[0], x_j[1] - x_i[1], x_j[2] - x_i[2]);
    const Eigen::Matrix<T, 3, 1> h = internal::UnrotateYaw(T(cos(x_i[3])), T(sin(x_i[3])), d) -
                                     m_.sensor_offset.cast<T>() - m_.z.cast<T>();
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r_out(residual);
    r_out = sqrt_information_.cast<T>() * h;
    return true;
  }

 private:
  DetectionObservation m_;
  Eigen::Matrix3d sqrt_information_;
};

std::unique_ptr<ceres::AutoDiffCostFunction<DetectionResidual, 3, 4, 4>> MakeDetectionAutoDiff(
    const DetectionObservation& observation);

std::unique_ptr<ceres::CostFunction> MakeDetectionCost(const DetectionObservation& observation,
                                                       JacobianMode mode = JacobianMode::kAnalytic);

}  // namespace swarmfuse

#endif  // SWARMFUSE_FACTORS_DETECTION_FACTOR_H_
