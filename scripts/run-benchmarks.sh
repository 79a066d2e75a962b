#!/usr/bin/env bash
# Runs the Google Benchmark programs of a build, writes one JSON file per
# program to out/benchmarks/, and regenerates docs/benchmarks.md (tables and
# docs/benchmarks_solve_time.png) from solve_benchmark's JSON.
#   scripts/run-benchmarks.sh BUILD_DIR [extra Google Benchmark flags]
# e.g. scripts/run-benchmarks.sh build --benchmark_filter=UwbRange
# BENCHMARKS="solve_benchmark" picks the programs (default: all below).
# --full_grid goes to solve_benchmark only (every combination; see
# docs/benchmarks.md).
set -euo pipefail
if [ $# -lt 1 ]; then
  echo "usage: scripts/run-benchmarks.sh BUILD_DIR [benchmark flags...]" >&2
  exit 2
fi
if [ ! -f "$1/CMakeCache.txt" ]; then
  echo "error: $1 is not a CMake build directory (no CMakeCache.txt)" >&2
  exit 2
fi
BUILD=$(cd "$1" && pwd)
shift
cd "$(dirname "$0")/.."
OUT=out/benchmarks
mkdir -p "$OUT"
PROGRAMS=${BENCHMARKS:-"factor_benchmark solve_benchmark paired_benchmark"}

build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$BUILD/CMakeCache.txt")
if [ "$build_type" != "Release" ]; then
  echo "warning: $BUILD is a '${build_type:-unset}' build; timings mean little outside Release" >&2
fi

# Google Benchmark's flags go to every program; ours only to solve_benchmark.
common=()
full=()
for a in "$@"; do
  if [ "$a" = "--full_grid" ]; then full=(--full_grid); else common+=("$a"); fi
done

run() {
  local name=$1
  shift
  local bin="$BUILD/benchmarks/$name"
  if [ ! -x "$bin" ]; then
    echo "error: $bin not found; build it with: cmake --build $BUILD --target $name" >&2
    exit 1
  fi
  "$bin" --benchmark_out="$OUT/$name.json" --benchmark_out_format=json "$@"
  echo "wrote $OUT/$name.json"
}

{
  echo "Load before the run: $(uptime)"
  echo "CPUs: $(nproc); build: ${build_type:-unset} ($BUILD)"
} >"$OUT/run_conditions.txt.tmp"
for p in $PROGRAMS; do
  case "$p" in
    solve_benchmark) run "$p" ${full[@]+"${full[@]}"} ${common[@]+"${common[@]}"} ;;
    *) run "$p" ${common[@]+"${common[@]}"} ;;
  esac
done
echo "Load after the run: $(uptime)" >>"$OUT/run_conditions.txt.tmp"
mv "$OUT/run_conditions.txt.tmp" "$OUT/run_conditions.txt"

if [ -f "$OUT/solve_benchmark.json" ]; then  # paired_benchmark.json too, when present
  PY=/usr/bin/python3
  [ -x "$PY" ] || PY=python3
  "$PY" scripts/benchmarks_report.py "$OUT" docs
fi
