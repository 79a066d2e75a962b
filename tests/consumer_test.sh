#!/usr/bin/env bash
# The CMake package as a user meets it (docs/library.md):
#   1. `cmake --install` this build into a temporary prefix;
#   2. configure and build tests/consumer, a project outside this tree, with
#      find_package(swarmfuse) and only that prefix, then run it (a factor and
#      the estimator);
#   3. configure swarmfuse itself with tests and benchmarks off (it must not
#      need them; configure only: building the libraries again is the build's job).
#
#   tests/consumer_test.sh BUILD_DIR CMAKE_GENERATOR [CXX_COMPILER [SANITIZER_FLAGS]]
# The consumer is built with the build's compiler and, in the sanitizer build,
# its sanitizer flags: the installed static libraries need their runtime.
set -euo pipefail
usage="usage: consumer_test.sh BUILD_DIR CMAKE_GENERATOR [CXX_COMPILER [SANITIZER_FLAGS]]"
build=${1:?$usage}
generator=${2:?$usage}
cxx=${3:-c++}
sanitize=${4:-}
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.txt"
echo "installed $(grep -c 'Installing:' "$tmp/install.txt") files into $tmp/prefix"
config=$(find "$tmp/prefix" -name swarmfuseConfig.cmake)
[[ -n "$config" ]] || { echo "no swarmfuseConfig.cmake was installed" >&2; exit 1; }
# The installed targets must not point back into the source or build tree.
if grep -rl -e "$src/" -e "$(cd "$build" && pwd)/" "$(dirname "$config")"; then
  echo "the installed package refers to the source or build tree" >&2
  exit 1
fi

cmake -S "$src/tests/consumer" -B "$tmp/consumer" -G "$generator" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_CXX_FLAGS="$sanitize" \
  -DCMAKE_EXE_LINKER_FLAGS="$sanitize" >"$tmp/consumer_configure.txt" ||
  { cat "$tmp/consumer_configure.txt" >&2; exit 1; }
cmake --build "$tmp/consumer" -j 2 >"$tmp/consumer_build.txt" ||
  { cat "$tmp/consumer_build.txt" >&2; exit 1; }
"$tmp/consumer/consumer"

cmake -S "$src" -B "$tmp/notests" -G "$generator" -DCMAKE_BUILD_TYPE=Release \
  -DSWARMFUSE_BUILD_TESTS=OFF -DSWARMFUSE_BUILD_BENCHMARKS=OFF >"$tmp/notests.txt" 2>&1 ||
  { cat "$tmp/notests.txt" >&2; exit 1; }
echo "swarmfuse configures with tests and benchmarks off"
