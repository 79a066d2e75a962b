# Issue 15 §3: is hover pruning cheap enough in accuracy to be on by default?
# The proposed preset (window 50, Schur) with pruning off and on, on every
# built-in scenario, on seeds used for nothing else (no setting was tuned on
# them): 4 scenarios × 3 seeds × 2 = 24 runs.
#   swarmfuse experiment --config docs/experiment.pruning_default.yaml --out out/pruning_default
scenarios: [two_drone_aggressive, three_drone, five_drone_formation, five_drone_sequential]
seeds: [71, 72, 73]
windows: [50]
pruning: [false, true]
strategies: [schur]
