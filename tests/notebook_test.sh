#!/usr/bin/env bash
# Runs a tiny experiment (tests/data/experiment_small.yaml) and executes
# notebooks/strategies.ipynb on it headless, then checks the figures exist.
#
#   tests/notebook_test.sh SWARMFUSE_BINARY_OR_BUILD_DIR
#
# Uses Debian's Python (/usr/bin/python3 with nbconvert, ipykernel, numpy,
# pandas, matplotlib: scripts/install-deps.sh), not whatever python3 is first
# on PATH. Exits 77 (a ctest skip) when those are missing.
set -euo pipefail

arg=${1:?usage: notebook_test.sh SWARMFUSE_BINARY_OR_BUILD_DIR}
if [[ -d "$arg" ]]; then swarmfuse="$arg/apps/swarmfuse"; else swarmfuse="$arg"; fi
[[ -x "$swarmfuse" ]] || { echo "not an executable: $swarmfuse" >&2; exit 1; }
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
py=/usr/bin/python3

if ! "$py" -c 'import nbconvert, ipykernel, numpy, pandas, matplotlib' 2>/dev/null; then
  echo "SKIP: $py lacks nbconvert/ipykernel/numpy/pandas/matplotlib" >&2
  exit 77
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
out="$tmp/experiment"

"$swarmfuse" experiment --config "$src/tests/data/experiment_small.yaml" --out "$out" --jobs 2

for f in runs.csv summary.md; do
  [[ -s "$out/$f" ]] || { echo "missing $out/$f" >&2; exit 1; }
done
rows=$(($(wc -l < "$out/runs.csv") - 1))
[[ $rows -eq 4 ]] || { echo "runs.csv has $rows rows, expected 4" >&2; exit 1; }

# The kernel must be Debian's Python too: the "python3" kernelspec of
# python3-ipykernel runs /usr/bin/python3. Agg: no display needed.
export SWARMFUSE_EXPERIMENT_DIR="$out" MPLBACKEND=Agg PYDEVD_DISABLE_FILE_VALIDATION=1
"$py" -m nbconvert --to notebook --execute \
  --ExecutePreprocessor.kernel_name=python3 --ExecutePreprocessor.timeout=120 \
  --output-dir "$tmp" --output strategies.executed.ipynb "$src/notebooks/strategies.ipynb"

for png in accuracy_vs_solve_time.png rmse_over_seeds.png error_over_time.png; do
  [[ -s "$out/$png" ]] || { echo "the notebook did not write $png" >&2; exit 1; }
done
echo "notebook ok: $(ls "$out"/*.png | xargs -n1 basename | tr '\n' ' ')"
