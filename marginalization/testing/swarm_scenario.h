// Test-only swarm: ground-truth trajectories and noisy VIO / UWB / prior
// factors from factors/, for nonlinear marginalization tests.
#ifndef SWARMFUSE_MARGINALIZATION_TESTING_SWARM_SCENARIO_H_
#define SWARMFUSE_MARGINALIZATION_TESTING_SWARM_SCENARIO_H_

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "core/pose4.h"
#include "factors/pose_prior_factor.h"
#include "factors/uwb_range_factor.h"
#include "factors/vio_motion_factor.h"

namespace swarmfuse::marginalization::testing {

struct SwarmNoise {
  double vio_pos_m = 0.02;
  double vio_yaw_rad = 0.005;
  double uwb_m = 0.05;
};

class SwarmScenario {
 public:
  SwarmScenario(int drones, int keyframes, unsigned seed, SwarmNoise noise = SwarmNoise())
      : rng_(seed), noise_(noise), truth_(drones) {
    std::normal_distribution<double> n(0.0, 1.0);
    for (int d = 0; d < drones; ++d) {
      Pose4 pose(3.0 * d, 2.0 * std::sin(d), 0.5 * d, 0.3 * d);
      for (int k = 0; k < keyframes; ++k) {
        truth_[d].push_back(pose);
        // About 1 m forward per keyframe, turning and climbing gently.
        pose = pose * Pose4(1.0 + 0.2 * n(rng_), 0.3 * n(rng_), 0.1 * n(rng_), 0.15 * n(rng_));
      }
    }
  }

  int drones() const { return static_cast<int>(truth_.size()); }
  const Pose4& truth(int drone, int keyframe) const { return truth_[drone][keyframe]; }

  // Truth perturbed by `sigma_m` / `sigma_rad`, an initial guess.
  Vector4 Perturbed(int drone, int keyframe, double sigma_m, double sigma_rad) {
    std::normal_distribution<double> n(0.0, 1.0);
    const Pose4& t = truth(drone, keyframe);
    return Pose4(t.p() + sigma_m * Eigen::Vector3d(n(rng_), n(rng_), n(rng_)),
                 t.yaw() + sigma_rad * n(rng_))
        .ToVector();
  }

  std::unique_ptr<ceres::CostFunction> Vio(int drone, int ka, int kb) {
    std::normal_distribution<double> n(0.0, 1.0);
    const Pose4 delta = Between(truth(drone, ka), truth(drone, kb));
    const double sp = noise_.vio_pos_m, sy = noise_.vio_yaw_rad;
    const Pose4 noisy(delta.p() + sp * Eigen::Vector3d(n(rng_), n(rng_), n(rng_)),
                      delta.yaw() + sy * n(rng_));
    const Vector4 inv_sigma(1 / sp, 1 / sp, 1 / sp, 1 / sy);
    return std::make_unique<VioMotionFactor>(noisy, Matrix4(inv_sigma.asDiagonal()));
  }

  std::unique_ptr<ceres::CostFunction> Range(int di, int dj, int k) {
    std::normal_distribution<double> n(0.0, 1.0);
    RangeObservation m;
    m.range_m = (truth(di, k).p() - truth(dj, k).p()).norm() + noise_.uwb_m * n(rng_);
    m.sigma_m = noise_.uwb_m;
    return std::make_unique<UwbRangeFactor>(m);
  }

  std::unique_ptr<ceres::CostFunction> Anchor(int drone, int k, double sigma = 0.01) {
    return std::make_unique<PosePriorFactor>(truth(drone, k), Matrix4::Identity() / sigma);
  }

 private:
  std::mt19937 rng_;
  SwarmNoise noise_;
  std::vector<std::vector<Pose4>> truth_;
};

}  // namespace swarmfuse::marginalization::testing

#endif  // SWARMFUSE_MARGINALIZATION_TESTING_SWARM_SCENARIO_H_
