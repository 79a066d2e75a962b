// Uses a swarmfuse factor and the estimator through the installed package.
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/messages.h"
#include "core/pose4.h"
#include "estimator/swarm_estimator.h"
#include "factors/uwb_range_factor.h"

int main() {
  using namespace swarmfuse;
  // A 5 m range between drones 3 m and 4 m apart: residual 0.
  RangeObservation m;
  m.range_m = 5.0;
  m.sigma_m = 0.1;
  const UwbRangeFactor factor(m);
  const double pi[4] = {0, 0, 0, 0}, pj[4] = {3, 4, 0, 0.5};
  const double* params[2] = {pi, pj};
  double residual = 1.0;
  if (!factor.Evaluate(params, &residual, nullptr) || std::abs(residual) > 1e-9) {
    std::printf("unexpected residual %g\n", residual);
    return 1;
  }

  // Drone 0's estimator, fed 6 s of two drones' VIO (each in its own VIO
  // frame), ranges and drone 0's detections of drone 1; drone 1 starts 3 m
  // ahead. Truth of ^{b_0}P_1 at t: (3, 0.2 t, 0), yaw 0.
  EstimatorOptions options;
  options.self = 0;
  SwarmEstimator estimator(options);
  std::vector<RelativeEstimate> solves, predictions;
  const double t_end = 6.0;
  for (int n = 0; n <= 600; ++n) {
    const double t = 0.01 * n;
    const Eigen::Vector3d p0(0.5 * t, 0.0, 1.0), p1(0.5 * t, 0.2 * t, 1.0);  // VIO frames
    const Eigen::Vector3d rel(3.0, 0.2 * t, 0.0);
    for (DroneId d : {0, 1}) {
      VioSample v;
      v.t = t;
      v.drone = d;
      v.p = d == 0 ? p0 : p1;
      v.v = Eigen::Vector3d(0.5, d == 0 ? 0.0 : 0.2, 0.0);
      estimator.OnMessage({d, t, v});
    }
    if (n % 2 == 0) {
      UwbRange r;
      r.t = t;
      r.from = 0;
      r.to = 1;
      r.range_m = rel.norm();
      estimator.OnMessage({0, t, r});
    }
    if (n % 5 == 0) {
      Detection det;
      det.t = t;
      det.observer = 0;
      det.target = 1;
      det.p = rel;
      estimator.OnMessage({0, t, det});
    }
    estimator.Advance(t, &solves);
  }
  estimator.Predict(t_end, &predictions);
  const Eigen::Vector3d truth(3.0, 0.2 * t_end, 0.0);
  double error = -1;
  for (const RelativeEstimate& e : predictions) {
    if (e.target == 1) error = (e.pose.p() - truth).norm();
  }
  std::printf(
      "consumer: residual %g; drone 0's estimator: %zu solve outputs, %zu predictions, "
      "error of drone 1 at t = %.0f s: %.4f m\n",
      residual, solves.size(), predictions.size(), t_end, error);
  if (error < 0 || error > 0.05) {
    std::printf("the estimator did not estimate drone 1\n");
    return 1;
  }
  std::printf("consumer ok\n");
  return 0;
}
