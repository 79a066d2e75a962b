#include "core/pose4.h"

#include <cmath>

namespace swarmfuse {

double WrapAngle(double a) {
  // Nearly every yaw is in range already, and remainder() costs ~20 ns: it
  // was 2% of a window's solve. remainder() returns such an a unchanged.
  if (a > -M_PI && a <= M_PI) return a;
  if (!std::isfinite(a)) return a;
  // remainder() maps to [−π, π]; fold −π onto π for a half-open range.
  double w = std::remainder(a, 2.0 * M_PI);
  if (w <= -M_PI) w += 2.0 * M_PI;
  return w;
}

Eigen::Matrix3d YawRotation(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Eigen::Matrix3d YawRotationDerivative(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix3d dR;
  dR << -s, -c, 0, c, -s, 0, 0, 0, 0;
  return dR;
}

Vector4 Pose4::ToVector() const {
  Vector4 v;
  v << p_, yaw_;
  return v;
}

void Pose4::ToArray(double* v) const {
  v[0] = p_.x();
  v[1] = p_.y();
  v[2] = p_.z();
  v[3] = yaw_;
}

Pose4 Pose4::Compose(const Pose4& other) const {
  return Pose4(p_ + R() * other.p_, yaw_ + other.yaw_);
}

Pose4 Pose4::Inverse() const { return Pose4(-(R().transpose() * p_), -yaw_); }

Eigen::Vector3d Pose4::TransformFrom(const Eigen::Vector3d& x, Matrix34* H_pose,
                                     Eigen::Matrix3d* H_point) const {
  const Eigen::Matrix3d Rm = R();
  if (H_pose) {
    H_pose->leftCols<3>().setIdentity();
    H_pose->col(3) = YawRotationDerivative(yaw_) * x;
  }
  if (H_point) *H_point = Rm;
  return p_ + Rm * x;
}

Eigen::Vector3d Pose4::TransformTo(const Eigen::Vector3d& x, Matrix34* H_pose,
                                   Eigen::Matrix3d* H_point) const {
  const Eigen::Matrix3d Rt = R().transpose();
  const Eigen::Vector3d d = x - p_;
  if (H_pose) {
    H_pose->leftCols<3>() = -Rt;
    H_pose->col(3) = YawRotationDerivative(yaw_).transpose() * d;
  }
  if (H_point) *H_point = Rt;
  return Rt * d;
}

Pose4 Pose4::Boxplus(const Vector4& delta) const {
  return Pose4(p_ + delta.head<3>(), yaw_ + delta[3]);
}

Vector4 Pose4::Boxminus(const Pose4& other) const { return Boxminus(ToVector(), other.ToVector()); }

Vector4 Pose4::Boxminus(const Vector4& x, const Vector4& x_bar) {
  Vector4 d = x - x_bar;
  d[3] = WrapAngle(d[3]);
  return d;
}

bool Pose4::IsApprox(const Pose4& other, double tol) const {
  return Boxminus(other).cwiseAbs().maxCoeff() <= tol;
}

Pose4 Between(const Pose4& a, const Pose4& b, Matrix4* H_a, Matrix4* H_b) {
  Matrix34 Hp;
  const Eigen::Vector3d d = a.TransformTo(b.p(), H_a ? &Hp : nullptr);
  if (H_a) {
    H_a->setZero();
    H_a->topRows<3>() = Hp;
    (*H_a)(3, 3) = -1.0;
  }
  if (H_b) {
    H_b->setZero();
    H_b->topLeftCorner<3, 3>() = a.R().transpose();
    (*H_b)(3, 3) = 1.0;
  }
  return Pose4(d, b.yaw() - a.yaw());
}

double YawFromQuaternion(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

Pose4 Pose4FromPose6(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  return Pose4(p, YawFromQuaternion(q));
}

Eigen::Matrix3d YawAlignedFromBody(const Eigen::Quaterniond& q_world_body) {
  return YawRotation(YawFromQuaternion(q_world_body)).transpose() *
         q_world_body.normalized().toRotationMatrix();
}

}  // namespace swarmfuse
