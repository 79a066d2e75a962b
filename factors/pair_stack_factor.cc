#include "factors/pair_stack_factor.h"

#include <stdexcept>

#include "factors/stacked_factor.h"

namespace swarmfuse {

PairStackFactor::PairStackFactor(DroneId first, const std::vector<RangeObservation>& ranges,
                                 const std::vector<DetectionObservation>& detections,
                                 const LossOptions& range_loss, const LossOptions& detection_loss,
                                 bool range_loss_long_only)
    : range_loss_(range_loss),
      detection_loss_(detection_loss),
      range_loss_long_only_(range_loss_long_only) {
  if (ranges.empty() && detections.empty()) {
    throw std::invalid_argument("PairStackFactor: no measurements");
  }
  range_data_.reserve(ranges.size());
  for (const RangeObservation& m : ranges) {
    ValidateRangeObservation(m);
    const bool reversed = m.i != first;
    range_data_.push_back({reversed ? m.arm_j : m.arm_i, reversed ? m.arm_i : m.arm_j,
                           m.range_m - m.bias_m, 1.0 / m.sigma_m});
  }
  detection_data_.reserve(detections.size());
  for (const DetectionObservation& d : detections) {
    detection_data_.push_back(
        {DetectionSqrtInformation(d), d.z + d.sensor_offset, d.observer != first});
  }
  set_num_residuals(static_cast<int>(range_data_.size() + 3 * detection_data_.size()));
  *mutable_parameter_block_sizes() = {4, 4};
}

bool PairStackFactor::Evaluate(double const* const* parameters, double* residuals,
                               double** jacobians) const {
  const double* xa = parameters[0];
  const double* xb = parameters[1];
  double ca, sa, cb, sb;
  internal::CosSin(xa[3], &ca, &sa);
  internal::CosSin(xb[3], &cb, &sb);
  double* Ja = jacobians ? jacobians[0] : nullptr;
  double* Jb = jacobians ? jacobians[1] : nullptr;
  const bool range_robust = range_loss_.kind() != LossKind::kNone;
  const bool detection_robust = detection_loss_.kind() != LossKind::kNone;
  int row = 0;
  for (const RangeData& r : range_data_) {
    double* ja = Ja ? Ja + 4 * row : nullptr;
    double* jb = Jb ? Jb + 4 * row : nullptr;
    internal::UwbRangeKernel(xa, xb, internal::RotateYaw(ca, sa, r.arm_a),
                             internal::RotateYaw(cb, sb, r.arm_b), r.corrected_range, r.inv_sigma,
                             residuals + row, ja, jb, range_robust ? &range_loss_ : nullptr,
                             range_loss_long_only_);
    row += 1;
  }
  for (const DetectionData& d : detection_data_) {
    double* ja = Ja ? Ja + 4 * row : nullptr;
    double* jb = Jb ? Jb + 4 * row : nullptr;
    // The kernel takes (observer, target).
    if (d.reversed) {
      internal::DetectionKernel(xb, xa, cb, sb, d.sqrt_information, d.target, residuals + row, jb,
                                ja);
    } else {
      internal::DetectionKernel(xa, xb, ca, sa, d.sqrt_information, d.target, residuals + row, ja,
                                jb);
    }
    if (detection_robust) RobustifyPairPart<3>(detection_loss_, residuals + row, ja, jb);
    row += 3;
  }
  return true;
}

}  // namespace swarmfuse
