#!/usr/bin/env bash
# `swarmfuse results` on a short piece of one MURP trial: the proposed row has
# no oracle, the start-heights row is marked as one, drift seeds give
# mean ± sd cells, and MAE columns stand beside the RMSE. Skips (77) without
# the dataset ($SWARMFUSE_DATA, else ../shared/datasets next to the source tree).
#
#   tests/results_test.sh SWARMFUSE_BINARY
set -euo pipefail
swarmfuse=${1:?usage: results_test.sh SWARMFUSE_BINARY}
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
data=${SWARMFUSE_DATA:-$src/../shared/datasets}
if [[ ! -d "$data/murp" ]]; then
  echo "SKIPPED: no MURP dataset under $data (set SWARMFUSE_DATA)"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$swarmfuse" results --data "$data" --only "MURP trial 16" --seeds 2 --max-duration 40 \
  --methods proposed proposed_heights vio_only --out "$tmp/results.md" > "$tmp/log.txt"
md="$tmp/results.md"
fail() { echo "$1" >&2; cat "$md" >&2; exit 1; }
grep -q "pos MAE \[m\] | yaw MAE \[°\]" "$md" || fail "no MAE columns"
grep -q "^| MURP trial 16 | swarmfuse (proposed) | – | " "$md" || fail "the proposed row has an oracle"
grep -q "^| MURP trial 16 | swarmfuse (proposed) + true start heights | start heights | " "$md" ||
  fail "the start-heights row is not marked as an oracle"
grep -q "^| MURP trial 16 | VIO only (true start alignment) | start alignments | [0-9.]* ± [0-9.]* |" \
  "$md" || fail "no mean ± sd over the two seeds"
[[ $(grep -c "importing (VIO seed" "$tmp/log.txt") == 2 ]] || { cat "$tmp/log.txt" >&2; exit 1; }
echo "ok"
