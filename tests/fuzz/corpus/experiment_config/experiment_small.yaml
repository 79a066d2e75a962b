# A tiny experiment for tests/notebook_test.sh and apps/experiment_test.cc:
# one ~30 s two-drone scenario, one seed, window 10, pruning off and on, two
# strategies (4 runs). Scenario paths are relative to this file.
scenarios: [short.yaml]
seeds: [1]
windows: [10]
pruning: [false, true]
strategies: [drop, schur]
