# Issue 15 §4: what the solver's early stop (estimator.solver.early_stop_decrease,
# default 0.01) costs in accuracy. This file runs the defaults; its twin
# experiment.early_stop_off.yaml the same grid with the early stop off and
# Jacobi scaling on (the settings before). Seeds 751-753 were used for nothing
# else; the 1% threshold was chosen on seeds 741-743 (docs/experiments.md).
# 4 scenarios × 3 seeds × 2 windows × 2 pruning = 48 runs each.
#   swarmfuse experiment --config docs/experiment.early_stop.yaml --out out/early_stop
#   swarmfuse experiment --config docs/experiment.early_stop_off.yaml --out out/early_stop_off
scenarios: [two_drone_aggressive, three_drone, five_drone_formation, five_drone_sequential]
seeds: [751, 752, 753]
windows: [50, 100]
pruning: [false, true]
strategies: [schur]
