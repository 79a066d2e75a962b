method: swarmfuse          # swarmfuse | paper | vio_only | ekf
threads: 2                 # estimators replayed in parallel
prediction_hz: 100         # real-time output rate
comm:                      # link model between drones (sim/comm_model.h)
  enabled: true
  loss_rate: 0.05
  latency_ms: 20
  jitter_ms: 5
  seed: 1
estimator:
  frame_rate_hz: 100       # frame tick
  frame_delay_s: 0.05      # frames are built this late, so broadcasts have arrived
  max_vio_gap_s: 0.2       # longest VIO gap interpolated over
  max_vio_extrapolation_s: 0.1
  max_prediction_extrapolation_s: 0.3
  keyframes:
    td0_m: 0.4             # keyframe when a drone moved this far...
    td1_m: 0.2             # ...or this far with a detection involving it
    max_interval_s: 1.0    # also after this long without one (0 = never)
    window_size: 50
    any_drone_motion: true # the motion rules apply to every drone (paper: drone k only)
    use_intermediate_measurements: true  # use ranges/detections between keyframes
    max_ranges_per_pair: 4
    max_detections_per_pair: 2
    max_measurement_age_s: 1.0
  pruning:                 # the paper's hover pruning
    enabled: false
    max_displacement_m: 0.02
    max_yaw_change_rad: 0.05
    max_span_s: 3.0        # a merged variable spans at most this long (VIO yaw drift); ≤ 0: no limit
    max_self_motion_m: 0.1 # ... and ends once drone k has moved this far (k's VIO drift); ≤ 0: no limit
    range_policy: drop     # drop (paper) | merge: a range between two hovering drones is dropped,
                           # or joins their existing measurement stack as one more row
  init:
    min_motion_m: 1.5      # path of k and i within the window, for range-only init
    min_ranges: 15
    min_detections: 3
    yaw_hypotheses: 8      # evenly over (−180°, 180°]
    translation_trials: 3
    small_yaw_assumption: false
    max_normalized_cost: 1.0
    ambiguity_ratio: 1.3   # a distinct trial this close in cost means "wait"
    reinit_normalized_cost: 30
    reinit_solves: 3
    retry_interval_s: 0.5  # a rejected initialization is retried after this long
    seed: 1
  solver:
    trust_region: levenberg_marquardt   # or dogleg
    num_threads: 2
    max_iterations: 10
    max_time_s: 0.2
    function_tolerance: 1.0e-6
    gradient_tolerance: 1.0e-10
    parameter_tolerance: 1.0e-8
    reuse_problem: true    # false rebuilds the Ceres problem each solve
  marginalization:
    strategy: schur        # drop | schur | schur_fej
    eigenvalue_threshold: 1.0e-8
  jacobians: analytic      # analytic | autodiff
  stack_measurements: true  # one Ceres block per variable pair (false: one per measurement)
  use_uwb: true
  init_uses_uwb: true
  use_detections: true
  uwb_sigma_m: 0.1         # when a range has no std (meta noise figure overrides)
  uwb_loss: {kind: cauchy, scale: 2.0}        # none | huber | cauchy; scale in σ
  detection_loss: {kind: huber, scale: 2.0}
  uwb_gate_m: 0.6          # |predicted − measured| gate after initialization (≤ 0: off)
  detection_gate_chi2: 30  # Mahalanobis² gate (≤ 0: off)
  detection_gate_prediction_sigma_m: 0.2  # σ of the prediction, added to the gate's covariance
  anonymous_match_gate_m: 0.6
  vio_noise: {c_p: 0.005, c_psi: 3.0e-6, min_pos_sigma_m: 0.005, min_yaw_sigma_rad: 1.745e-3}
