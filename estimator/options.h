// Every option of the estimator of one drone, one struct per component.
#ifndef SWARMFUSE_ESTIMATOR_OPTIONS_H_
#define SWARMFUSE_ESTIMATOR_OPTIONS_H_

#include "core/swarm_log.h"
#include "estimator/alignment_initializer.h"
#include "estimator/association.h"
#include "estimator/factor_builder.h"
#include "estimator/frame_builder.h"
#include "estimator/health_monitor.h"
#include "estimator/keyframe_policy.h"
#include "graph/sliding_window_graph.h"
#include "marginalization/marginalize.h"

namespace swarmfuse {

struct EstimatorOptions {
  DroneId self = 0;
  FrameOptions frames;
  KeyframeOptions keyframes;
  HoverPruningOptions pruning;
  FactorOptions factors;
  AssociationOptions association;
  InitializationOptions init;
  HealthOptions health;
  SolverOptions solver;
  // Strategy (drop, schur, schur_fej) and its numerical settings.
  marginalization::MarginalizationOptions marginalization;
  // Each solve output carries the marginal covariance of the relative pose,
  // from the window's information (SlidingWindowGraph::MarginalCovariances):
  // one more factorization per solve.
  bool output_covariance = false;
  // Compute latency in the real-time stream. 0: the prediction uses a
  // solve's alignments at once (offline replay: deterministic). F > 0: it
  // uses them only F × the solve's measured wall time after the solve
  // started, as on a board F times slower (1 = this machine; 10 and 50 ≈ an
  // embedded board); the real-time stream then depends on this machine's
  // load. The solve outputs themselves are not delayed.
  double compute_slowdown = 0.0;
};

// Copies antennas, range calibration and the range σ from a log's meta.
void ApplyLogMeta(const LogMeta& meta, EstimatorOptions* options);

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_OPTIONS_H_
