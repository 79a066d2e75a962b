// Scalar helpers shared by the analytic factors and their autodiff twins. They
// are templated on the scalar so that double and ceres::Jet take the same path.
#ifndef SWARMFUSE_FACTORS_SCALAR_MATH_H_
#define SWARMFUSE_FACTORS_SCALAR_MATH_H_

#include <ceres/jet.h>

#include <cmath>
#include <limits>

#include "core/pose4.h"

namespace swarmfuse::internal {

// The value part of a scalar, with derivatives dropped (Jets nest).
inline double ScalarPart(double x) { return x; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& x) {
  return ScalarPart(x.a);
}

// Wraps an angle to (−π, π]. For Jets the value is shifted by a constant
// multiple of 2π, so the derivative passes through unchanged (d wrap/da = 1).
inline double WrapYaw(double a) { return WrapAngle(a); }
template <typename T>
T WrapYaw(const T& a) {
  const double s = ScalarPart(a);
  return a + (WrapAngle(s) - s);
}

// cos ψ and sin ψ through a two-entry per-thread cache. A measurement stack
// evaluates several factors at the same two yaws in a row, and the
// trigonometry was the largest single cost of a window's evaluation.
inline void CosSin(double yaw, double* c, double* s) {
  struct Entry {
    double yaw = std::numeric_limits<double>::quiet_NaN();  // never equal: empty
    double c = 1.0, s = 0.0;
  };
  thread_local Entry cache[2];
  thread_local int next = 0;
  for (const Entry& e : cache) {
    if (e.yaw == yaw) {
      *c = e.c;
      *s = e.s;
      return;
    }
  }
  Entry& e = cache[next];
  next ^= 1;
  e.yaw = yaw;
  e.c = std::cos(yaw);
  e.s = std::sin(yaw);
  *c = e.c;
  *s = e.s;
}

// R(ψ)·v and R(ψ)ᵀ·v for a rotation about +z, given c = cos ψ, s = sin ψ.
template <typename T, typename V>
Eigen::Matrix<T, 3, 1> RotateYaw(const T& c, const T& s, const V& v) {
  return Eigen::Matrix<T, 3, 1>(c * v[0] - s * v[1], s * v[0] + c * v[1], T(v[2]));
}
template <typename T, typename V>
Eigen::Matrix<T, 3, 1> UnrotateYaw(const T& c, const T& s, const V& v) {
  return Eigen::Matrix<T, 3, 1>(c * v[0] + s * v[1], -s * v[0] + c * v[1], T(v[2]));
}

}  // namespace swarmfuse::internal

#endif  // SWARMFUSE_FACTORS_SCALAR_MATH_H_
