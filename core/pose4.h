// 4-DoF pose algebra: position p ∈ R³ and yaw ψ about the gravity axis.
//
// A Pose4 T = (p, ψ) maps a point x from its local frame to the parent
// frame as T·x = p + R(ψ)·x, with R(ψ) the rotation about +z. Roll and pitch
// are observable from gravity and are dropped; what remains is the group
// SE(2)×R acting on R³.
//
// Tangent convention. Variables are stored as 4-vectors [x, y, z, ψ] and
// perturbed additively in the parent frame:
//   T ⊞ δ = (p + δp, wrap(ψ + δψ)),    A ⊟ B = (p_A − p_B, wrap(ψ_A − ψ_B)).
// This matches a Euclidean Ceres parameter block whose residuals wrap yaw,
// so analytic Jacobians here are exactly what Ceres expects.
#ifndef SWARMFUSE_CORE_POSE4_H_
#define SWARMFUSE_CORE_POSE4_H_

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace swarmfuse {

using Vector4 = Eigen::Matrix<double, 4, 1>;
using Matrix4 = Eigen::Matrix<double, 4, 4>;
using Matrix34 = Eigen::Matrix<double, 3, 4>;

// Wraps an angle to (−π, π].
double WrapAngle(double a);

// Rotation about +z by yaw, and its derivative with respect to yaw.
Eigen::Matrix3d YawRotation(double yaw);
Eigen::Matrix3d YawRotationDerivative(double yaw);

class Pose4 {
 public:
  Pose4() : p_(Eigen::Vector3d::Zero()), yaw_(0.0) {}
  Pose4(const Eigen::Vector3d& p, double yaw) : p_(p), yaw_(WrapAngle(yaw)) {}
  Pose4(double x, double y, double z, double yaw) : Pose4(Eigen::Vector3d(x, y, z), yaw) {}

  // From a stored parameter block [x, y, z, ψ].
  static Pose4 FromVector(const Vector4& v) { return Pose4(v.head<3>(), v[3]); }
  static Pose4 FromArray(const double* v) { return Pose4(v[0], v[1], v[2], v[3]); }
  Vector4 ToVector() const;
  void ToArray(double* v) const;

  const Eigen::Vector3d& p() const { return p_; }
  double yaw() const { return yaw_; }
  Eigen::Matrix3d R() const { return YawRotation(yaw_); }

  // this · other.
  Pose4 Compose(const Pose4& other) const;
  Pose4 operator*(const Pose4& other) const { return Compose(other); }
  Pose4 Inverse() const;

  // T·x = p + R(ψ)·x. Optional Jacobians with respect to this pose (3×4, in the
  // ⊞ tangent) and to the point (3×3).
  Eigen::Vector3d TransformFrom(const Eigen::Vector3d& x, Matrix34* H_pose = nullptr,
                                Eigen::Matrix3d* H_point = nullptr) const;
  // T⁻¹·x = R(ψ)ᵀ·(x − p): a parent-frame point expressed in this pose's frame.
  Eigen::Vector3d TransformTo(const Eigen::Vector3d& x, Matrix34* H_pose = nullptr,
                              Eigen::Matrix3d* H_point = nullptr) const;

  // Tangent-space operators (see the file comment).
  Pose4 Boxplus(const Vector4& delta) const;
  Vector4 Boxminus(const Pose4& other) const;
  // x ⊟ x̄ on stored parameter blocks [x, y, z, ψ], whose yaws a solver may
  // have moved out of (−π, π]: the difference, its yaw wrapped.
  static Vector4 Boxminus(const Vector4& x, const Vector4& x_bar);

  bool IsApprox(const Pose4& other, double tol = 1e-9) const;

 private:
  Eigen::Vector3d p_;
  double yaw_;
};

// between(a, b) = a⁻¹·b, with optional 4×4 Jacobians in the ⊞ tangent:
//   d  = R(ψ_a)ᵀ (p_b − p_a),  dψ = ψ_b − ψ_a
//   ∂d/∂p_a = −R_aᵀ, ∂d/∂ψ_a = R'_aᵀ (p_b − p_a), ∂d/∂p_b = R_aᵀ,
//   ∂dψ/∂ψ_a = −1,   ∂dψ/∂ψ_b = 1.
Pose4 Between(const Pose4& a, const Pose4& b, Matrix4* H_a = nullptr, Matrix4* H_b = nullptr);

// Heading of the body x axis of a rotation in a gravity-aligned (z up) frame.
double YawFromQuaternion(const Eigen::Quaterniond& q);

// A 6-DoF pose in a gravity-aligned frame becomes a Pose4; roll/pitch dropped.
Pose4 Pose4FromPose6(const Eigen::Vector3d& p, const Eigen::Quaterniond& q);

// Rotation taking a body-frame vector into the yaw-aligned body frame (z along
// gravity up, x along the heading): R_z(ψ)ᵀ·R_world_body. It only holds the
// body's roll and pitch. For a camera, right-multiply by R_body_camera.
Eigen::Matrix3d YawAlignedFromBody(const Eigen::Quaterniond& q_world_body);

}  // namespace swarmfuse

#endif  // SWARMFUSE_CORE_POSE4_H_
