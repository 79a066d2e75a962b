#!/usr/bin/env bash
# Identity check for refactors that must not change behaviour (issue #14).
#
#   scripts/identity-check.sh produce BINARY OUT [DATA]
#       Simulates / imports the logs with BINARY and runs every case into OUT:
#         the demo's three scenarios (seed 2026) × its three presets
#         (proposed, no_uwb, no_detection; comm seed 2026, as `swarmfuse demo`),
#         the paper preset on three_drone (seed 2026),
#         MiLUV cirObstacles_3_random_0 and MURP trial 16, imported as
#         `swarmfuse results` imports them (VIO seed 1; MURP: calibration trial
#         13, VIO at 100 Hz), with the proposed and paper presets.
#       Beyond those (paths the demo never takes): five_drone_sequential (seed
#       2026) with hover pruning (range_policy merge), with pruning and one
#       block per measurement (merged ranges), and with schur_fej.
#       solver.max_time_s is lifted (1e9 s) so that no solve depends on timing.
#       DATA defaults to $SWARMFUSE_DATA, then ../shared/datasets.
#   scripts/identity-check.sh compare BEFORE AFTER
#       Compares two OUT trees file by file, byte for byte, except the timing
#       fields (the solve_ms column of solves.csv and wall_s of run.json) and
#       provenance.json (binary, paths and commit).
#       A differing estimates file is reported with its largest absolute
#       difference in x, y, z (m) and yaw (rad). Exits 1 on any difference.
#   scripts/identity-check.sh all BEFORE_BINARY AFTER_BINARY WORKDIR
#       produce with both (BEFORE's tree is reused when WORKDIR/before exists),
#       then compare.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3

produce() {
  local bin=$1 out=$2
  local data=${3:-${SWARMFUSE_DATA:-$here/../../shared/datasets}}
  mkdir -p "$out/logs" "$out/config"
  out=$(cd "$out" && pwd)
  cat >"$out/config/sim.yaml" <<'EOF'
comm:
  seed: 2026
estimator:
  solver:
    max_time_s: 1.0e9
EOF
  cat >"$out/config/data.yaml" <<'EOF'
estimator:
  solver:
    max_time_s: 1.0e9
EOF
  cat >"$out/config/pruning.yaml" <<'EOF'
comm:
  seed: 2026
estimator:
  pruning:
    enabled: true
    range_policy: merge
  solver:
    max_time_s: 1.0e9
EOF
  cat >"$out/config/pruning_single.yaml" <<'EOF'
comm:
  seed: 2026
estimator:
  stack_measurements: false
  pruning:
    enabled: true
    range_policy: merge
  solver:
    max_time_s: 1.0e9
EOF
  cat >"$out/config/fej.yaml" <<'EOF'
comm:
  seed: 2026
estimator:
  marginalization:
    strategy: schur_fej
  solver:
    max_time_s: 1.0e9
EOF
  local sc preset
  for sc in two_drone_aggressive three_drone five_drone_formation; do
    rm -rf "$out/logs/$sc"
    "$bin" simulate --scenario "$sc" --seed 2026 --out "$out/logs/$sc" >/dev/null 2>&1
    for preset in proposed no_uwb no_detection; do
      run_case "$bin" "$out" "$sc" "$preset" sim
    done
  done
  run_case "$bin" "$out" three_drone paper sim
  rm -rf "$out/logs/five_drone_sequential"
  "$bin" simulate --scenario five_drone_sequential --seed 2026 \
    --out "$out/logs/five_drone_sequential" >/dev/null 2>&1
  for config in pruning pruning_single fej; do
    run_case "$bin" "$out" five_drone_sequential proposed "$config" "$config"
  done
  if [[ -d "$data/miluv" ]]; then
    rm -rf "$out/logs/miluv"
    "$bin" import miluv --src "$data/miluv" --seed 1 --quiet --out "$out/logs/miluv"
    rm -rf "$out/logs/murp16"
    "$bin" import murp --src "$data/murp" --trial 16 --calibration-trial 13 --vio-rate 100 \
      --seed 1 --quiet --out "$out/logs/murp16"
    for preset in proposed paper; do
      run_case "$bin" "$out" miluv "$preset" data
      run_case "$bin" "$out" murp16 "$preset" data
    done
  else
    echo "identity-check: no datasets at $data; MiLUV and MURP skipped" >&2
  fi
}

run_case() {
  local bin=$1 out=$2 log=$3 preset=$4 config=$5
  local dir="$out/runs/$log/${6:-$preset}"
  rm -rf "$dir"
  echo "identity-check: $log / ${6:-$preset}" >&2
  "$bin" run --log "$out/logs/$log" --preset "$preset" --config "$out/config/$config.yaml" \
    --out "$dir" >/dev/null 2>&1
}

compare() {
  "$py" - "$1" "$2" <<'EOF'
import csv, json, os, sys

a_root, b_root = sys.argv[1], sys.argv[2]
TIMING = {"solves.csv": ["solve_ms"], "run.json": ["wall_s"]}
# provenance.json records the binary, the command line (paths) and the git
# commit: it differs between any two builds by design.
SKIP = {"provenance.json"}

def files(root):
    out = set()
    for d, _, fs in os.walk(root):
        for f in fs:
            out.add(os.path.relpath(os.path.join(d, f), root))
    return out

def strip(path, data):
    name = os.path.basename(path)
    if name not in TIMING:
        return data
    if name.endswith(".json"):
        j = json.loads(data)
        for k in TIMING[name]:
            j.pop(k, None)
        return json.dumps(j, sort_keys=True).encode()
    rows = list(csv.reader(data.decode().splitlines()))
    drop = [rows[0].index(c) for c in TIMING[name] if rows and c in rows[0]]
    return "\n".join(",".join(v for i, v in enumerate(r) if i not in drop) for r in rows).encode()

def max_diff(a, b):
    ra = list(csv.DictReader(a.decode().splitlines()))
    rb = list(csv.DictReader(b.decode().splitlines()))
    if len(ra) != len(rb):
        return "row count %d vs %d" % (len(ra), len(rb))
    worst = {"x": 0.0, "y": 0.0, "z": 0.0, "yaw": 0.0}
    where = {}
    for i, (p, q) in enumerate(zip(ra, rb)):
        if (p["t"], p["target"], p["kind"]) != (q["t"], q["target"], q["kind"]):
            return "row %d differs in t/target/kind" % (i + 2)
        for k in worst:
            d = abs(float(p[k]) - float(q[k]))
            if d > worst[k]:
                worst[k], where[k] = d, i + 2
    return ", ".join("%s %.3g (line %s)" % (k, v, where.get(k, "-")) for k, v in worst.items())

fa, fb = files(a_root), files(b_root)
bad = 0
for f in sorted(fa ^ fb):
    print("only in %s: %s" % (a_root if f in fa else b_root, f))
    bad += 1
same = skipped = 0
for f in sorted(fa & fb):
    if os.path.basename(f) in SKIP:
        skipped += 1
        continue
    with open(os.path.join(a_root, f), "rb") as x, open(os.path.join(b_root, f), "rb") as y:
        da, db = x.read(), y.read()
    if strip(f, da) == strip(f, db):
        same += 1
        continue
    bad += 1
    note = max_diff(da, db) if os.path.basename(f).startswith("estimates_") else ""
    print("DIFFERS: %s %s" % (f, note))
print("identity-check: %d files identical (timing fields excluded), %d differ, %d provenance.json "
      "not compared" % (same, bad, skipped))
sys.exit(1 if bad else 0)
EOF
}

case "${1:-}" in
  produce) produce "$2" "$3" "${4:-}" ;;
  compare) compare "$2" "$3" ;;
  all)
    [[ -d "$4/before" ]] || produce "$2" "$4/before"
    produce "$3" "$4/after"
    compare "$4/before" "$4/after"
    ;;
  *)
    sed -n '2,22p' "$0" >&2
    exit 2
    ;;
esac
