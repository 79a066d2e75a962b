#!/usr/bin/env bash
# End-to-end checks of the outputs users' tools read (issue #19):
#
#   tests/outputs_test.sh export SWARMFUSE_BINARY
#     simulate a short flight, run, eval --json --errors, export as TUM, KITTI
#     and a ROS bag; tests/export_check.py reads the files as evo would and
#     checks that APE/RPE from them equal eval's, pair by pair.
#   tests/outputs_test.sh rosbag SWARMFUSE_BINARY
#     a simulated log → a bag written by ROS's Python library
#     (tests/rosbag_roundtrip.py) → `swarmfuse import rosbag` → the imported
#     log compared with the original; then run and eval on it.
#
# Uses Debian's /usr/bin/python3. Exits 77 (a ctest skip) when a part it
# needs is missing: python3-rosbag, or a swarmfuse built without ROS bags.
set -euo pipefail

mode=${1:?usage: outputs_test.sh export|rosbag SWARMFUSE_BINARY}
swarmfuse=${2:?usage: outputs_test.sh export|rosbag SWARMFUSE_BINARY}
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

has_rosbag_build() {
  # A build without ROS bags says so and fails; any other outcome means support.
  ! "$swarmfuse" export --log /nonexistent --results /nonexistent --format rosbag \
    --out "$tmp/probe" 2>&1 | grep -q "without ROS bag support"
}
has_python_rosbag() {
  "$py" -c 'import rosbag, nav_msgs.msg, geometry_msgs.msg, sensor_msgs.msg' 2>/dev/null
}

simulate_and_run() {
  "$swarmfuse" simulate --scenario "$src/tests/data/short_two_drone.yaml" --seed 11 \
    --out "$tmp/log" --quiet
  "$swarmfuse" run --log "$tmp/log" --out "$tmp/results" >"$tmp/run.txt"
}

# run wrote provenance.json (checked against hashes computed here), eval's
# metrics.json points to it, its effective options given back as --config
# reproduce the estimates, and a second run into the same directory is
# refused without --force.
check_provenance() {
  "$py" - "$tmp/results/provenance.json" "$tmp/log" "$tmp/metrics.json" "$swarmfuse" <<'EOF'
import hashlib, json, os, subprocess, sys
prov_path, log, metrics, swarmfuse = sys.argv[1:]
p = json.load(open(prov_path))
line = subprocess.run([swarmfuse, "--version"], capture_output=True, text=True).stdout
assert f"swarmfuse {p['swarmfuse_version']} (git {p['git_commit']}" in line, (line, p)
assert p["command"] == "run" and p["command_line"][1] == "run", p["command_line"]
assert p["log"]["path"] == os.path.abspath(log), (p["log"]["path"], log)
assert p["log"]["provenance"]["kind"] == "simulated", p["log"]["provenance"]
files = {}
for root, _, names in os.walk(log):
    for n in names:
        f = os.path.join(root, n)
        files[os.path.relpath(f, log)] = hashlib.sha256(open(f, "rb").read()).hexdigest()
assert p["log"]["files_sha256"] == files, (sorted(p["log"]["files_sha256"]), sorted(files))
assert json.load(open(metrics))["provenance"] == prov_path, "metrics.json does not point to it"
assert "estimator:" in p["effective_options"], p.get("effective_options")
open(os.path.join(os.path.dirname(metrics), "effective.yaml"), "w").write(p["effective_options"])
print(f"provenance ok: {len(files)} log files hashed, commit {p['git_commit'][:12]}")
EOF
  # The effective options, given back as a config, reproduce the run byte for byte.
  "$swarmfuse" run --log "$tmp/log" --config "$tmp/effective.yaml" --out "$tmp/results_again" \
    >/dev/null
  for f in "$tmp"/results/estimates_*.csv; do
    cmp "$f" "$tmp/results_again/$(basename "$f")" ||
      { echo "FAIL: the effective options did not reproduce $(basename "$f")" >&2; exit 1; }
  done
  echo "effective options reproduce the run"
  if "$swarmfuse" run --log "$tmp/log" --out "$tmp/results" >"$tmp/rerun.txt" 2>&1; then
    echo "FAIL: run wrote into a non-empty directory without --force" >&2; exit 1
  fi
  grep -q "use --force" "$tmp/rerun.txt" || { cat "$tmp/rerun.txt" >&2; exit 1; }
  "$swarmfuse" run --log "$tmp/log" --out "$tmp/results" --force >/dev/null
  echo "run --force ok"
}

case "$mode" in
  export)
    simulate_and_run
    "$swarmfuse" eval --log "$tmp/log" --results "$tmp/results" --json "$tmp/metrics.json" \
      --errors "$tmp/errors.csv" --rpe-delta 0.5
    "$swarmfuse" export --log "$tmp/log" --results "$tmp/results" --format tum --out "$tmp/tum"
    "$swarmfuse" export --log "$tmp/log" --results "$tmp/results" --format kitti --out "$tmp/kitti"
    bag=()
    if has_rosbag_build && has_python_rosbag; then
      "$swarmfuse" export --log "$tmp/log" --results "$tmp/results" --format rosbag \
        --stamp-offset 1.7e9 --out "$tmp/bag"
      bag=(--bag "$tmp/bag/estimates.bag")
    else
      echo "note: no ROS bag part (swarmfuse without ROS bags, or no python3-rosbag)"
    fi
    "$py" "$src/tests/export_check.py" --metrics "$tmp/metrics.json" --errors "$tmp/errors.csv" \
      --tum "$tmp/tum" --kitti "$tmp/kitti" --rpe-delta 0.5 ${bag[@]+"${bag[@]}"}
    check_provenance
    ;;
  rosbag)
    has_rosbag_build || { echo "SKIP: $swarmfuse was built without ROS bag support" >&2; exit 77; }
    has_python_rosbag || { echo "SKIP: $py lacks python3-rosbag and the message packages" >&2; exit 77; }
    "$swarmfuse" simulate --scenario "$src/tests/data/short_two_drone.yaml" --seed 11 \
      --out "$tmp/log" --quiet
    "$py" "$src/tests/rosbag_roundtrip.py" write "$tmp/log" "$tmp/flight.bag" "$tmp/topics.yaml"
    "$swarmfuse" import rosbag --bag "$tmp/flight.bag" --config "$tmp/topics.yaml" \
      --out "$tmp/imported"
    "$py" "$src/tests/rosbag_roundtrip.py" compare "$tmp/log" "$tmp/imported"
    "$swarmfuse" run --log "$tmp/imported" --out "$tmp/results" >"$tmp/run.txt"
    "$swarmfuse" eval --log "$tmp/imported" --results "$tmp/results" --json "$tmp/metrics.json"
    "$py" - "$tmp/metrics.json" <<'EOF'
import json, sys
m = json.load(open(sys.argv[1]))
assert m["overall"]["n"] > 1000, m["overall"]["n"]
assert m["rmse_pos_m"] < 1.0, m["rmse_pos_m"]  # a sanity bound, not a target
print(f"imported log: run and eval ok, position RMSE {m['rmse_pos_m']:.3f} m over {m['overall']['n']} samples")
EOF
    ;;
  *)
    echo "unknown mode $mode" >&2
    exit 2
    ;;
esac
