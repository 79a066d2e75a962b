#!/usr/bin/env bash
# One entry point for the README commands:
#   scripts/dev.sh test    install deps, build, run every test (what CI runs)
#   scripts/dev.sh demo    install deps, build, run the demo
#   scripts/dev.sh bench   install deps, build, run the benchmarks
#   scripts/dev.sh build   install deps, build
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${SWARMFUSE_BUILD_DIR:-$ROOT/build}
JOBS=${JOBS:-$(nproc)}

bash scripts/install-deps.sh
# ROS bag support is optional for a hand-made build; here the packages were just
# installed, so its absence is an error rather than tests that silently vanish.
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSWARMFUSE_REQUIRE_ROSBAG=ON >/dev/null
cmake --build "$BUILD" -j "$JOBS"

case "${1:-build}" in
  build) ;;
  test)
    ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS"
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
    echo "usage: scripts/dev.sh {build|test|demo|bench}" >&2
    exit 2
    ;;
esac
