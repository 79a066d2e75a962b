# Issue 15 §2: the paper's hover pruning exactly (no span or self-motion limit
# on a merged variable; ranges between two hovering drones dropped) in the
# paper-faithful pipeline (`preset: paper`), window 100, on both five-drone
# flights, seeds used for nothing else: 2 scenarios × 2 seeds × 2 = 8 runs.
#   swarmfuse experiment --config docs/experiment.paper_pruning.yaml --out out/paper_pruning
# The rows, variables and speed-up of the same rule: paired_benchmark
# (docs/benchmarks.md, "paper's pruning").
preset: paper
estimator:
  pruning:
    max_span_s: 0
    max_self_motion_m: 0
    range_policy: drop
scenarios: [five_drone_sequential, five_drone_formation]
seeds: [81, 82]
windows: [100]
pruning: [false, true]
strategies: [drop]
