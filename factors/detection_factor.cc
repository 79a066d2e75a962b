#include "factors/detection_factor.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "factors/noise.h"

namespace swarmfuse {
namespace {

void RequirePositive(const char* field, double v) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string(field) + " must be positive and finite, got " +
                                std::to_string(v));
}

void RequireFinite(const char* field, const Eigen::Vector3d& v) {
  if (!v.allFinite()) throw std::invalid_argument(std::string(field) + " has non-finite entries");
}

}  // namespace

Eigen::Matrix3d DetectionCovariance(const Eigen::Vector3d& p_in_frame, double sigma_depth_m,
                                    double sigma_bearing_rad) {
  RequireFinite("DetectionCovariance: p_in_frame", p_in_frame);
  RequirePositive("DetectionCovariance: sigma_depth_m", sigma_depth_m);
  RequirePositive("DetectionCovariance: sigma_bearing_rad", sigma_bearing_rad);
  const double range = p_in_frame.norm();
  const double var_depth = sigma_depth_m * sigma_depth_m;
  if (range < 1e-9) return var_depth * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d u = p_in_frame / range;
  const Eigen::Matrix3d uu = u * u.transpose();
  const double lateral = range * sigma_bearing_rad;
  return var_depth * uu + lateral * lateral * (Eigen::Matrix3d::Identity() - uu);
}

double DetectionDepthSigma(double range_m, const DetectionNoiseOptions& options) {
  return options.depth_sigma_base_m + options.depth_sigma_per_m2 * range_m * range_m;
}

Eigen::Matrix3d DetectionCovariance(const Eigen::Vector3d& p_in_frame,
                                    const DetectionNoiseOptions& options) {
  RequirePositive("DetectionNoiseOptions.depth_sigma_base_m", options.depth_sigma_base_m);
  if (!(options.depth_sigma_per_m2 >= 0.0) || !std::isfinite(options.depth_sigma_per_m2))
    throw std::invalid_argument("DetectionNoiseOptions.depth_sigma_per_m2 must be >= 0, got " +
                                std::to_string(options.depth_sigma_per_m2));
  return DetectionCovariance(p_in_frame, DetectionDepthSigma(p_in_frame.norm(), options),
                             options.bearing_sigma_rad);
}

Eigen::Vector3d PredictDetection(const Pose4& pose_i, const Pose4& pose_j,
                                 const Eigen::Vector3d& sensor_offset) {
  return pose_i.TransformTo(pose_j.p()) - sensor_offset;
}

Eigen::Matrix3d DetectionSqrtInformation(const DetectionObservation& m) {
  RequireFinite("DetectionObservation: z", m.z);
  RequireFinite("DetectionObservation: sensor_offset", m.sensor_offset);
  return SqrtInformationFromCovariance<3>(m.covariance, "DetectionObservation: covariance");
}

DetectionObservation MakeDetectionObservation(const Eigen::Vector3d& z,
                                              const Eigen::Matrix3d& covariance,
                                              const Eigen::Vector3d& sensor_offset) {
  DetectionObservation m;
  m.z = z;
  m.covariance = covariance;
  m.sensor_offset = sensor_offset;
  return m;
}

DetectionFactor::DetectionFactor(const DetectionObservation& observation)
    : m_(observation),
      sqrt_information_(DetectionSqrtInformation(observation)),
      target_(observation.z + observation.sensor_offset) {}

bool DetectionFactor::Evaluate(double const* const* parameters, double* residuals,
                               double** jacobians) const {
  const double* xi = parameters[0];
  const double* xj = parameters[1];
  double c, s;
  internal::CosSin(xi[3], &c, &s);
  internal::DetectionKernel(xi, xj, c, s, sqrt_information_, target_, residuals,
                            jacobians ? jacobians[0] : nullptr, jacobians ? jacobians[1] : nullptr);
  return true;
}

Eigen::Vector3d DetectionFactor::Predicted(const Pose4& pose_i, const Pose4& pose_j) const {
  return PredictDetection(pose_i, pose_j, m_.sensor_offset);
}

Eigen::Vector3d DetectionFactor::Error(const Pose4& pose_i, const Pose4& pose_j) const {
  return Predicted(pose_i, pose_j) - m_.z;
}

double DetectionFactor::SquaredMahalanobis(const Pose4& pose_i, const Pose4& pose_j) const {
  return (sqrt_information_ * Error(pose_i, pose_j)).squaredNorm();
}

std::unique_ptr<ceres::AutoDiffCostFunction<DetectionResidual, 3, 4, 4>> MakeDetectionAutoDiff(
    const DetectionObservation& observation) {
  return std::make_unique<ceres::AutoDiffCostFunction<DetectionResidual, 3, 4, 4>>(
      new DetectionResidual(observation));
}

std::unique_ptr<ceres::CostFunction> MakeDetectionCost(const DetectionObservation& observation,
                                                       JacobianMode mode) {
  if (mode == JacobianMode::kAutoDiff) return MakeDetectionAutoDiff(observation);
  return std::make_unique<DetectionFactor>(observation);
}

}  // namespace swarmfuse
