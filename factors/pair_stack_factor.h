// Every range and detection between two poses (x_a, x_b) as one residual
// block, with the analytic kernels of UwbRangeFactor and DetectionFactor.
//
// StackedFactor holds any cost functions; this one holds the measurements
// themselves, contiguously, so an evaluation computes the two yaws' sine and
// cosine once and makes no virtual call or pointer chase per measurement.
// Rows: the ranges (one each), then the detections (three each). Each part's
// robust loss is applied inside the block as in StackedFactor (RobustifyPart,
// here inline and unrolled: RobustifyPairPart), so cost and gradient equal
// those of separate robustified blocks.
#ifndef SWARMFUSE_FACTORS_PAIR_STACK_FACTOR_H_
#define SWARMFUSE_FACTORS_PAIR_STACK_FACTOR_H_

#include <ceres/cost_function.h>

#include <vector>

#include "factors/detection_factor.h"
#include "factors/loss.h"
#include "factors/uwb_range_factor.h"

namespace swarmfuse {

class PairStackFactor final : public ceres::CostFunction {
 public:
  // The observations between drone `first`'s pose (x_a, block 0) and the
  // other drone's (x_b): a range whose i, or a detection whose observer, is
  // not `first` is taken reversed. Each kind's loss applies per measurement
  // (kNone: plain squares); with range_loss_long_only, the range loss only
  // where a range is longer than predicted. Throws std::invalid_argument on an invalid
  // observation (e.g. σ ≤ 0) or loss scale, or when both lists are empty.
  PairStackFactor(DroneId first, const std::vector<RangeObservation>& ranges,
                  const std::vector<DetectionObservation>& detections,
                  const LossOptions& range_loss, const LossOptions& detection_loss,
                  bool range_loss_long_only = false);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  size_t num_ranges() const { return range_data_.size(); }
  size_t num_detections() const { return detection_data_.size(); }
  bool detection_reversed(size_t i) const { return detection_data_[i].reversed; }
  // First row of detection i.
  int detection_row(size_t i) const { return static_cast<int>(range_data_.size() + 3 * i); }

 private:
  // Ranges in the (a, b) order: arm_a on x_a.
  struct RangeData {
    Eigen::Vector3d arm_a, arm_b;
    double corrected_range, inv_sigma;
  };
  struct DetectionData {
    Eigen::Matrix3d sqrt_information;
    Eigen::Vector3d target;  // z + sensor offset
    bool reversed;
  };

  std::vector<RangeData> range_data_;
  std::vector<DetectionData> detection_data_;
  InlineLoss range_loss_, detection_loss_;
  bool range_loss_long_only_;  // UwbRangeKernel's long_only
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_FACTORS_PAIR_STACK_FACTOR_H_
