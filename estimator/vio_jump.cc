#include "estimator/vio_jump.h"

#include <Eigen/Geometry>
#include <cmath>

namespace swarmfuse {

std::optional<VioJump> LocateVioJump(const std::deque<VioSample>& samples, Time after,
                                     double min_step_m, double min_step_yaw_rad, double max_gap_s) {
  std::optional<VioJump> best;
  double best_score = 1.0;  // a step must reach one of the two thresholds
  for (size_t i = 1; i < samples.size(); ++i) {
    const VioSample& a = samples[i - 1];
    const VioSample& b = samples[i];
    const double dt = b.t - a.t;
    if (b.t <= after || dt <= 0 || dt > max_gap_s) continue;
    const Eigen::Vector3d predicted = a.p + a.v * dt;
    const Pose4 pa = ToPose4(a), pb = ToPose4(b);
    const double dyaw = WrapAngle(pb.yaw() - pa.yaw());
    const double step_m = (b.p - predicted).norm();
    const double score = std::max(step_m / min_step_m, std::abs(dyaw) / min_step_yaw_rad);
    if (score < best_score) continue;
    best_score = score;
    // J maps the predicted pose (old frame) onto the sample after the jump.
    const Eigen::Matrix3d R = YawRotation(dyaw);
    best = VioJump{b.t, Pose4(b.p - R * predicted, dyaw), step_m, std::abs(dyaw)};
  }
  return best;
}

VioSample TransformedVio(const VioSample& s, const Pose4& C) {
  VioSample out = s;
  const Eigen::Matrix3d R = C.R();
  out.p = C.TransformFrom(s.p);
  out.v = R * s.v;
  out.q = Eigen::Quaterniond(Eigen::AngleAxisd(C.yaw(), Eigen::Vector3d::UnitZ())) * s.q;
  out.q.normalize();
  return out;
}

}  // namespace swarmfuse
