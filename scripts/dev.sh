#!/usr/bin/env bash
# One entry point for the README commands:
#   scripts/dev.sh test           install deps, build, run every test twice (plain, then
#                                 AddressSanitizer + UndefinedBehaviorSanitizer), then every
#                                 fuzz target for 30 s (what CI runs)
#   scripts/dev.sh test-sanitize  only the sanitizer pass and the fuzz smoke runs
#   scripts/dev.sh demo           install deps, build, run the demo
#   scripts/dev.sh bench          install deps, build, run the benchmarks
#   scripts/dev.sh build          install deps, build
# Build trees: $SWARMFUSE_BUILD_DIR (default build/) and $SWARMFUSE_SANITIZE_DIR (default
# build-sanitize/, clang). docs/robustness.md describes the sanitizer pass.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${SWARMFUSE_BUILD_DIR:-$ROOT/build}
SANITIZE=${SWARMFUSE_SANITIZE_DIR:-$ROOT/build-sanitize}
JOBS=${JOBS:-$(nproc)}

# The second pass: clang at -O1 with ASan and UBSan (any report fails the
# test), on the whole tree but the benchmarks, with the fuzz targets. It stays
# within CI's budget through the precompiled headers and lld (docs/robustness.md,
# "Time in CI"). Tests labelled no_sanitizer (third-party code that cannot run
# instrumented), realtime (they measure the nodes against the wall clock) and
# long (minutes of rendering under instrumentation) run in the plain pass only.
sanitizer_pass() {
  CC=clang CXX=clang++ cmake -S . -B "$SANITIZE" -G Ninja -DCMAKE_BUILD_TYPE=None \
    -DCMAKE_CXX_FLAGS="-O1 -gline-tables-only" -DSWARMFUSE_SANITIZE=ON -DSWARMFUSE_FUZZ=ON \
    -DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=lld -DCMAKE_SHARED_LINKER_FLAGS=-fuse-ld=lld \
    -DSWARMFUSE_BUILD_BENCHMARKS=OFF -DSWARMFUSE_FUZZ_SMOKE_S="${SWARMFUSE_FUZZ_SMOKE_S:-30}" \
    >/dev/null
  cmake --build "$SANITIZE" -j "$JOBS"
  export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:strict_string_checks=1:check_initialization_order=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  export LSAN_OPTIONS="suppressions=$ROOT/tests/sanitizer/lsan.supp:print_suppressions=0"
  ctest --test-dir "$SANITIZE" --output-on-failure -j "$JOBS" -LE 'no_sanitizer|realtime|long|fuzz_smoke'
  ctest --test-dir "$SANITIZE" --output-on-failure -j "$JOBS" -L fuzz_smoke
}

bash scripts/install-deps.sh
if [ "${1:-build}" != test-sanitize ]; then
  # ROS bag support is optional for a hand-made build; here the packages were
  # just installed, so its absence is an error rather than tests that vanish.
  cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSWARMFUSE_REQUIRE_ROSBAG=ON >/dev/null
  cmake --build "$BUILD" -j "$JOBS"
fi

case "${1:-build}" in
  build) ;;
  test)
    ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS"
    sanitizer_pass
    ;;
  test-sanitize)
    sanitizer_pass
    ;;
  demo)
    shift
    "$BUILD/apps/swarmfuse" demo "$@"
    ;;
  bench)
    shift
    bash scripts/run-benchmarks.sh "$BUILD" "$@"
    ;;
  *)
    echo "usage: scripts/dev.sh {build|test|test-sanitize|demo|bench}" >&2
    exit 2
    ;;
esac
