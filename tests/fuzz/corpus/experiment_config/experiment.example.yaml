# Example experiment for `swarmfuse experiment` (docs/experiments.md):
#
#   swarmfuse experiment --config docs/experiment.example.yaml --out out/experiment
#
# Every combination of the five axes below is one run:
# 1 scenario × 3 seeds × 3 windows × 2 pruning × 3 strategies = 54 runs.

# Built-in names (two_drone_aggressive, three_drone, five_drone_formation,
# five_drone_sequential: the same formations flown one drone at a time) or
# scenario YAML files; relative paths are from this file's directory.
scenarios: [five_drone_formation]
# Simulation seeds. Each (scenario, seed) is simulated once and shared by all
# of its runs; the link model's losses follow the seed too.
seeds: [1, 2, 3]
# Sliding-window sizes (keyframes).
windows: [10, 20, 100]
# Hover pruning off and on.
pruning: [false, true]
# Marginalization of the oldest keyframe.
strategies: [drop, schur, schur_fej]

# Optional: skip this many seconds after each pair's initialization when
# scoring (as `swarmfuse eval --settle`). Default 0.
settle_s: 0
# Optional: rate of timeseries/<run_id>.csv, per drone pair. Default 10.
timeseries_hz: 10

# Optional base options for every run, with the schema of a run config
# (docs/estimator-config.md): `preset`, `estimator`, `comm`, `threads`,
# `prediction_hz`. The grid sets estimator.keyframes.window_size,
# estimator.pruning.enabled and estimator.marginalization.strategy, so those
# three may not appear here.
estimator:           # these values are the defaults, shown for the syntax
  keyframes:
    td0_m: 0.4
  pruning:
    max_displacement_m: 0.02
comm:
  enabled: true      # the simulated link (loss, latency); false delivers everything at once
  # loss_rate: 0.05
  # latency_ms: 20
