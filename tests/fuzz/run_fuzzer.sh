#!/usr/bin/env bash
# Runs one libFuzzer target from its seed corpus for a while:
#   tests/fuzz/run_fuzzer.sh FUZZER SEED_DIR WORK_DIR SECONDS [libFuzzer flags...]
# New inputs go to WORK_DIR/corpus (the seeds in the repository stay as they
# are), crashes to WORK_DIR/crash-*; the last line printed is the summary
# (executions, time, crashes). Exit status non-zero on any crash or report.
set -euo pipefail
fuzzer=$1 seeds=$2 work=$3 seconds=$4
shift 4
mkdir -p "$work/corpus"
rm -f "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-*
log="$work/fuzz.log"
status=0
"$fuzzer" "$work/corpus" "$seeds" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 \
  -artifact_prefix="$work/" -print_final_stats=1 "$@" >"$log" 2>&1 || status=$?
runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
crashes=$(ls "$work" | grep -c -E '^(crash|leak|timeout|oom)-' || true)
echo "$(basename "$fuzzer"): $runs executions in ${seconds} s, $crashes crash file(s) in $work"
if [ "$status" -ne 0 ]; then
  tail -n 40 "$log"
fi
exit "$status"
