// Several measurements on the same variables as one Ceres residual block.
//
// Ceres pays a fixed price per residual block (bookkeeping, a virtual call,
// a scatter into the Jacobian), and a window holds many small ones: up to
// four ranges and two detections per drone pair and keyframe. Stacking all
// the measurements between two variables into one block keeps their rows and
// removes that overhead.
//
// Each part keeps its own robust loss, applied inside the block, because one
// loss over the stacked norm would let one outlier down-weight its
// neighbours. A part with residual r, s = ‖r‖² and loss ρ contributes
//
//   r̃ = w(s)·r,   w(s) = √(ρ(s)/s),   so   ½‖r̃‖² = ½ρ(s),
//   ∂r̃/∂x = w·J + 2w'(s)·r·(rᵀJ),   w' = (ρ'(s)·s − ρ(s)) / (2s²·w),
//
// and then J̃ᵀr̃ = ρ'(s)·Jᵀr: the same cost and gradient as Ceres' own
// robustified block, so the same minimum. Only the Gauss-Newton curvature
// differs from Ceres' Triggs correction (both are positive semi-definite).
// Without a loss, w = 1 and the part passes through unchanged.
#ifndef SWARMFUSE_FACTORS_STACKED_FACTOR_H_
#define SWARMFUSE_FACTORS_STACKED_FACTOR_H_

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "factors/loss.h"

namespace swarmfuse {

class StackedFactor final : public ceres::CostFunction {
 public:
  struct Part {
    std::shared_ptr<const ceres::CostFunction> cost;
    std::shared_ptr<const ceres::LossFunction> loss;  // may be null
    // The part takes the stack's two blocks in the other order, e.g. a
    // detection of a by b in the stack of (a, b).
    bool reversed = false;
    // A one-row part whose residual is positive passes unrobustified: a UWB
    // range's loss on its longer-than-predicted side only (UwbRangeKernel).
    bool loss_negative_only = false;
  };

  // Every part must take the stack's parameter blocks (those of the first
  // part, in its order); a reversed part must have exactly two. Throws
  // std::invalid_argument otherwise or when `parts` is empty. Parts are
  // shared so that a stack can be rebuilt with one more part cheaply.
  explicit StackedFactor(std::vector<Part> parts);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const std::vector<Part>& parts() const { return parts_; }
  // First row of part i in the stacked residual.
  int row_offset(size_t i) const { return offsets_[i]; }

 private:
  std::vector<Part> parts_;
  std::vector<int> offsets_;
};

// Applies the in-block robust loss of one part in place: `r` has `m` rows,
// `jacobians[b]` (row-major m × sizes[b], or null) the part's Jacobians.
// Exposed for tests.
void RobustifyPart(const ceres::LossFunction& loss, int m, const std::vector<int32_t>& sizes,
                   double* r, double** jacobians);

// RobustifyPart of an M-row part on two 4-parameter blocks (ja, jb: row-major
// M × 4, or null), with the loss inline: the same arithmetic, unrolled.
template <int M>
inline void RobustifyPairPart(const InlineLoss& loss, double* r, double* ja, double* jb) {
  double s, w, dw;
  if (!PartWeights<M>(loss, r, &s, &w, &dw)) return;
  for (int i = 0; i < M; ++i) r[i] *= w;
  for (double* J : {ja, jb}) {
    if (!J) continue;
    if constexpr (M == 1) {  // a plain rescale, (w + 2w's)·J
      const double f = w + 2.0 * dw * s;
      for (int c = 0; c < 4; ++c) J[c] *= f;
    } else {  // w·J + 2w'·r·(rᵀJ), with r = r̃/w
      const double k = 2.0 * dw / w;
      double rtj[4];
      for (int c = 0; c < 4; ++c) {
        double acc = 0;
        for (int i = 0; i < M; ++i) acc += r[i] * J[i * 4 + c];
        rtj[c] = acc / w;
      }
      for (int i = 0; i < M; ++i) {
        for (int c = 0; c < 4; ++c) J[i * 4 + c] = w * J[i * 4 + c] + k * r[i] * rtj[c];
      }
    }
  }
}

}  // namespace swarmfuse

#endif  // SWARMFUSE_FACTORS_STACKED_FACTOR_H_
