# The hover-pruning experiment of docs/experiments.md ("What limits hover
# pruning"): both five-drone flights, 108 runs, about 15 min on 2 cores.
#   swarmfuse experiment --config docs/experiment.pruning.yaml --out out/pruning
# For the speed-ups, rerun the window-100 cells with --jobs 1.
scenarios: [five_drone_formation, five_drone_sequential]
seeds: [31, 32, 33]
windows: [10, 20, 100]
pruning: [false, true]
strategies: [drop, schur, schur_fej]
