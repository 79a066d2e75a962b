#!/usr/bin/env bash
# `swarmfuse oracle-ranges`: the copy of a simulated log has every range at
# its true antenna distance (exact), or only the ranges near it (inliers),
# validates as a log, and says in its provenance that it used the truth.
#
#   tests/oracle_ranges_test.sh SWARMFUSE_BINARY
set -euo pipefail
swarmfuse=${1:?usage: oracle_ranges_test.sh SWARMFUSE_BINARY}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

"$swarmfuse" simulate --scenario three_drone --seed 5 --out "$dir/log" --quiet
out=$("$swarmfuse" oracle-ranges --log "$dir/log" --out "$dir/exact" --mode exact)
echo "$out"
n=$(($(wc -l < "$dir/log/uwb.csv") - 1))
[[ "$out" == *"$n ranges read, $n rewritten, 0 dropped"* ]] || { echo "expected all $n rewritten" >&2; exit 1; }
"$swarmfuse" check --log "$dir/exact" > /dev/null
grep -q "ORACLE: ranges rewritten from the ground truth (oracle-ranges exact)" "$dir/exact/meta.yaml" ||
  { echo "the copy's provenance does not mark the oracle" >&2; exit 1; }
# The simulated ranges are noisy; the exact ones are not.
[[ "$(cmp -s "$dir/log/uwb.csv" "$dir/exact/uwb.csv"; echo $?)" == 1 ]] ||
  { echo "exact left uwb.csv as it was" >&2; exit 1; }

out=$("$swarmfuse" oracle-ranges --log "$dir/log" --out "$dir/in" --mode inliers --value 0.05)
echo "$out"
kept=$(($(wc -l < "$dir/in/uwb.csv") - 1))
((kept > 0 && kept < n)) || { echo "inliers 0.05 kept $kept of $n" >&2; exit 1; }
"$swarmfuse" check --log "$dir/in" > /dev/null

if "$swarmfuse" oracle-ranges --log "$dir/log" --out "$dir/g" --mode gauss 2> "$dir/err"; then
  echo "gauss without --value was accepted" >&2
  exit 1
fi
grep -q "gauss mode needs a value > 0" "$dir/err" || { cat "$dir/err" >&2; exit 1; }
echo "ok"
