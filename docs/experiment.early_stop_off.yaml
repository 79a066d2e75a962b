# Issue 15 §4: the twin of experiment.early_stop.yaml (see there), with the
# solver's settings from before the early stop: Ceres' own stopping rules and
# its Jacobi scaling.
#   swarmfuse experiment --config docs/experiment.early_stop_off.yaml --out out/early_stop_off
scenarios: [two_drone_aggressive, three_drone, five_drone_formation, five_drone_sequential]
seeds: [751, 752, 753]
windows: [50, 100]
pruning: [false, true]
strategies: [schur]
estimator:
  solver:
    early_stop_decrease: 0
    jacobi_scaling: true
