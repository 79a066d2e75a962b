#!/usr/bin/env bash
# The compute-latency table of docs/benchmarks.md (issue 15 §5): the real-time
# RMSE of the proposed preset when each solve's result reaches the 100 Hz
# prediction only F × its measured time after it started (a board F times
# slower than this machine; estimator.compute_slowdown), F = 0 (instant), 1,
# 10 and 50, on built-in scenarios with seeds used for nothing else; each
# with the solver's early stop (the default) and without it
# (estimator.solver.early_stop_decrease 0: Ceres' own stopping rules).
#   scripts/latency-table.sh BUILD_DIR [OUT_DIR]   (default out/latency)
# Prints a Markdown table. F > 0 depends on this machine's load: run it quiet.
set -euo pipefail
BUILD=${1:?usage: scripts/latency-table.sh BUILD_DIR [OUT_DIR]}
OUT=${2:-out/latency}
SF="$BUILD/apps/swarmfuse"
[ -x "$SF" ] || { echo "error: $SF not found (build the swarmfuse target)" >&2; exit 1; }
mkdir -p "$OUT"
echo "| scenario | seed | solver | F = 0 (instant) | F = 1 | F = 10 | F = 50 | solve ms median, p95 (F = 1) |"
echo "|---|---|---|---|---|---|---|---|"
for scenario in five_drone_formation three_drone; do
  for seed in 91 92; do
    log="$OUT/$scenario-$seed/log"
    [ -d "$log" ] || "$SF" simulate --scenario "$scenario" --seed "$seed" --out "$log" >/dev/null
    for stop in default 0; do
      label="early stop"
      [ "$stop" = 0 ] && label="no early stop"
      row="| $scenario | $seed | $label |"
      timing=""
      for f in 0 1 10 50; do
        res="$OUT/$scenario-$seed/stop$stop-F$f"
        cfg="$OUT/F$f-stop$stop.yaml"
        printf 'estimator:\n  compute_slowdown: %s\n' "$f" >"$cfg"
        # "default" keeps the preset's early stop; 0 turns it off.
        [ "$stop" = 0 ] && printf '  solver:\n    early_stop_decrease: 0\n' >>"$cfg"
        "$SF" run --log "$log" --config "$cfg" --out "$res" --force >/dev/null 2>&1
        "$SF" eval --log "$log" --results "$res" --json "$res/eval.json" >/dev/null
        rmse=$(/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print('%.3f m' % j['rmse_pos_m'])" "$res/eval.json")
        row+=" $rmse |"
        if [ "$f" = 1 ]; then
          timing=$(/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print('%.1f, %.1f' % (j['solve_ms_median'], j['solve_ms_p95']))" "$res/eval.json")
        fi
    done
    echo "$row $timing |"
    done
  done
done
