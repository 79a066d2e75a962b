# The fault table of docs/robustness.md:
#
#   swarmfuse experiment --config docs/robustness.yaml --out out/robustness --no-timeseries
#
# five_drone_formation on seeds used nowhere else (no setting was tuned on
# them), the default estimator (window 50, Schur marginalization, no hover
# pruning), and every fault of issue 16 against the clean run of the same
# seed: 3 seeds × 18 settings = 54 runs.
scenarios: [five_drone_formation]
seeds: [101, 102, 103]
windows: [50]
pruning: [false]
strategies: [schur]
# The clean run loses no packet (the faults below set the loss); latency and
# jitter stay those of the link model (20 ± 5 ms).
comm:
  loss_rate: 0
faults:
  - {name: loss_10, loss: 0.1}
  - {name: loss_30, loss: 0.3}
  - {name: loss_50, loss: 0.5}
  - {name: loss_70, loss: 0.7}
  # Drone 4 stops at mid flight (its data, its broadcasts, the ranges to it
  # and the detections of it), for good or for 20 s.
  - {name: drone_lost, lost_drone: 4}
  - {name: drone_back_20s, lost_drone: 4, back_after_s: 20}
  # On top of the scenario's own 4% NLOS ranges and 1% false detections per image.
  - {name: nlos_5, uwb_outliers: 0.05}
  - {name: nlos_10, uwb_outliers: 0.10}
  - {name: nlos_20, uwb_outliers: 0.20}
  - {name: false_det_1, false_positives: 0.01}
  - {name: false_det_5, false_positives: 0.05}
  - {name: clock_10ms, clock_offset_ms: 10}
  - {name: clock_50ms, clock_offset_ms: 50}
  - {name: vio_jump_3m, vio_drone: 2, vio_jump_m: 3}
  - {name: vio_reset, vio_drone: 2, vio_reset: true}
  - {name: duplicates_20, duplicates: 0.2}
  - {name: reorder_20, reorder: 0.2, reorder_delay_ms: 100}
