// Costs of the joint placement of two unplaced drones a and b
// (estimator/joint_initializer.h).
//
// Both alignments are unknown: x = (T_a, T_b), two 4-blocks. A two-pose
// factor sees each of its poses as either fixed (a placed drone's) or
// T_d ∘ V_d with V_d the drone's VIO pose, so that by the chain rule
//   ∂r/∂T_d = ∂r/∂P · ∂(T_d∘V_d)/∂T_d,   ∂(T∘V)/∂T = [[I, R'(ψ_T)·p_V], [0, 1]],
// summed over the factor's poses on T_d, zero for an alignment it does not
// touch. A range between a and b is one such cost on both blocks.
//
// An anonymous sighting is of one of several drones, unknown which: its
// cost is a max-mixture (Olson & Agarwal, RSS 2012) of one detection cost
// per drone it could be of, the component with the least χ² at x. The
// switch makes the cost piecewise smooth, which is what lets one fit label
// the sightings and place both drones together.
#ifndef SWARMFUSE_ESTIMATOR_JOINT_ALIGNMENT_COST_H_
#define SWARMFUSE_ESTIMATOR_JOINT_ALIGNMENT_COST_H_

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <array>
#include <limits>
#include <memory>
#include <vector>

#include "core/pose4.h"

namespace swarmfuse {

// One pose of a factor: fixed, or T_{block} ∘ V.
struct JointPose {
  int block = -1;  // -1: fixed
  Pose4 pose;      // the fixed pose, or V

  static JointPose Fixed(const Pose4& P) { return {-1, P}; }
  static JointPose Aligned(int block, const Pose4& V) { return {block, V}; }
};

class JointAlignmentCost : public ceres::CostFunction {
 public:
  // `base` has two 4-blocks, the poses `first` and `second`.
  JointAlignmentCost(std::unique_ptr<ceres::CostFunction> base, JointPose first, JointPose second)
      : base_(std::move(base)), poses_{first, second} {
    set_num_residuals(base_->num_residuals());
    mutable_parameter_block_sizes()->push_back(4);
    mutable_parameter_block_sizes()->push_back(4);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    double pose[2][4];
    Pose4 T[2];
    for (int i = 0; i < 2; ++i) {
      const JointPose& jp = poses_[i];
      if (jp.block < 0) {
        jp.pose.ToArray(pose[i]);
        continue;
      }
      T[i] = Pose4::FromArray(parameters[jp.block]);
      (T[i] * jp.pose).ToArray(pose[i]);
    }
    const double* blocks[2] = {pose[0], pose[1]};
    const int n = num_residuals();
    if (!jacobians) return base_->Evaluate(blocks, residuals, nullptr);
    using RowMat = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;
    RowMat J[2] = {RowMat(n, 4), RowMat(n, 4)};
    double* jac[2] = {J[0].data(), J[1].data()};
    if (!base_->Evaluate(blocks, residuals, jac)) return false;
    for (int b = 0; b < 2; ++b) {
      if (jacobians[b]) Eigen::Map<RowMat>(jacobians[b], n, 4).setZero();
    }
    for (int i = 0; i < 2; ++i) {
      const JointPose& jp = poses_[i];
      if (jp.block < 0 || !jacobians[jp.block]) continue;
      Matrix4 D = Matrix4::Identity();
      D.block<3, 1>(0, 3) = YawRotationDerivative(T[i].yaw()) * jp.pose.p();
      Eigen::Map<RowMat>(jacobians[jp.block], n, 4) += J[i] * D;
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> base_;
  std::array<JointPose, 2> poses_;
};

// The max-mixture of whitened costs with the same residual count.
class MaxMixtureCost : public ceres::CostFunction {
 public:
  explicit MaxMixtureCost(std::vector<std::unique_ptr<JointAlignmentCost>> components)
      : components_(std::move(components)) {
    set_num_residuals(components_.front()->num_residuals());
    mutable_parameter_block_sizes()->push_back(4);
    mutable_parameter_block_sizes()->push_back(4);
  }

  // The component with the least squared residual at x (-1 if none evaluates).
  int Best(double const* const* parameters) const {
    std::vector<double> r(num_residuals());
    int best = -1;
    double best_sq = std::numeric_limits<double>::infinity();
    for (size_t c = 0; c < components_.size(); ++c) {
      if (!components_[c]->Evaluate(parameters, r.data(), nullptr)) continue;
      const double sq = Eigen::Map<const Eigen::VectorXd>(r.data(), r.size()).squaredNorm();
      if (sq < best_sq) best_sq = sq, best = static_cast<int>(c);
    }
    return best;
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int best = Best(parameters);
    return best >= 0 && components_[best]->Evaluate(parameters, residuals, jacobians);
  }

 private:
  std::vector<std::unique_ptr<JointAlignmentCost>> components_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_JOINT_ALIGNMENT_COST_H_
