// A two-pose factor seen as a function of one drone's VIO-frame alignment.
//
// During initialization drone i's poses are not free: P_i = T ∘ V, with V its
// VIO pose and T the unknown 4-DoF alignment of its VIO frame in drone k's.
// The other pose of the factor is held fixed. By the chain rule
//   ∂r/∂T = ∂r/∂P_i · ∂(T∘V)/∂T,   ∂(T∘V)/∂T = [[I, R'(ψ_T)·p_V], [0, 1]].
#ifndef SWARMFUSE_ESTIMATOR_ALIGNMENT_COST_H_
#define SWARMFUSE_ESTIMATOR_ALIGNMENT_COST_H_

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "core/pose4.h"

namespace swarmfuse {

// The settings every initialization trial shares (AlignmentInitializer,
// JointInitializer). Each trial fits alignments from a guess that may be far
// off. A Cauchy scale of one whitened unit keeps a range or detection that
// the guess does not yet explain from dominating, so trials converge to
// their basin; 40 iterations let a distant start settle (trials that need
// more are losers anyway: the lowest cost wins). A sighting within χ²(3) at
// 99% of a trial is explained by it.
constexpr double kTrialCauchyScale = 1.0;
constexpr int kTrialMaxIterations = 40;
constexpr double kSightingInlierChi2 = 11.34;

// Pose P moved by the target's VIO motion between its keyframe and a
// detection (DetectionObservation::target_delta): the detection's z is the
// target at its own time. For an aligned pose, T∘V moved = T∘(V moved).
inline Pose4 AtDetection(const Pose4& P, const Eigen::Vector3d& delta) {
  return Pose4(P.p() + P.R() * delta, P.yaw());
}

class AlignmentCost : public ceres::CostFunction {
 public:
  // `base` has two 4-blocks; block `aligned_block` (0 or 1) is T∘V, the other
  // is `fixed`.
  AlignmentCost(std::unique_ptr<ceres::CostFunction> base, int aligned_block, const Pose4& V,
                const Pose4& fixed)
      : base_(std::move(base)), aligned_(aligned_block), V_(V) {
    fixed.ToArray(fixed_);
    set_num_residuals(base_->num_residuals());
    mutable_parameter_block_sizes()->push_back(4);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Pose4 T = Pose4::FromArray(parameters[0]);
    double pose[4];
    (T * V_).ToArray(pose);
    const double* blocks[2];
    blocks[aligned_] = pose;
    blocks[1 - aligned_] = fixed_;
    const int n = num_residuals();
    if (!jacobians || !jacobians[0]) {
      return base_->Evaluate(blocks, residuals, nullptr);
    }
    Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> J(n, 4);
    double* jac[2] = {nullptr, nullptr};
    jac[aligned_] = J.data();
    if (!base_->Evaluate(blocks, residuals, jac)) return false;
    Matrix4 D = Matrix4::Identity();
    D.block<3, 1>(0, 3) = YawRotationDerivative(T.yaw()) * V_.p();
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>>(jacobians[0], n, 4) =
        J * D;
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> base_;
  int aligned_;
  Pose4 V_;
  double fixed_[4];
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_ALIGNMENT_COST_H_
