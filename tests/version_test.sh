#!/usr/bin/env bash
# `swarmfuse --version` and `swarmfuse version` name this build: the project's
# version, and the git commit of the source tree it was built from.
#
#   tests/version_test.sh SWARMFUSE_BINARY PROJECT_VERSION
set -euo pipefail
swarmfuse=${1:?usage: version_test.sh SWARMFUSE_BINARY PROJECT_VERSION}
version=${2:?usage: version_test.sh SWARMFUSE_BINARY PROJECT_VERSION}
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

line=$("$swarmfuse" --version)
[[ "$("$swarmfuse" version)" == "$line" ]] || { echo "version and --version differ" >&2; exit 1; }
re='^swarmfuse ([^ ]+) \(git ([0-9a-f]{40}|unknown)(, modified tracked files)?, [A-Za-z]*\)$'
[[ "$line" =~ $re ]] || { echo "unexpected --version line: $line" >&2; exit 1; }
[[ "${BASH_REMATCH[1]}" == "$version" ]] ||
  { echo "--version says ${BASH_REMATCH[1]}, CMake's project version is $version" >&2; exit 1; }
if head=$(git -C "$src" rev-parse HEAD 2>/dev/null); then
  [[ "${BASH_REMATCH[2]}" == "$head" ]] ||
    { echo "--version says commit ${BASH_REMATCH[2]}, the source tree is at $head (rebuild?)" >&2; exit 1; }
fi
echo "ok: $line"
