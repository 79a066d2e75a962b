#!/usr/bin/env bash
# The figures of docs/nodes.md: `swarmfuse swarm` against `swarmfuse run` on
# three_drone, with and without loss, the bytes each drone sends, a kill and
# restart, and the compute slowdown. Network namespaces need root; without
# it those rows are skipped.
#   bash scripts/measure-nodes.sh [build-dir] [out-dir] [seeds...]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
OUT=${2:-out/nodes}
shift 2 2>/dev/null || true
SEEDS=${*:-7 8}
B="$BUILD/apps/swarmfuse"
RATE=${RATE:-5}
PY=/usr/bin/python3
mkdir -p "$OUT"
printf 'comm: {loss_rate: 0.0}\n' > "$OUT/noloss.yaml"
printf 'comm: {loss_rate: 0.3}\n' > "$OUT/loss30.yaml"
printf 'comm: {loss_rate: 0.0}\nestimator: {pruning: {enabled: false}}\n' > "$OUT/kill.yaml"
NETNS=1
if [ "$(id -u)" != 0 ] || ! ip netns list > /dev/null 2>&1; then NETNS=0; fi

rmse() {  # results dir → "pos_m yaw_deg"
  "$B" eval --log "$1" --results "$2" --json "$2/metrics.json" > /dev/null
  $PY -c "import json,sys; j=json.load(open(sys.argv[1])); print(f\"{j['rmse_pos_m']:.4f} {j['rmse_yaw_deg']:.3f}\")" "$2/metrics.json"
}

row() {  # label log results
  read -r pos yaw < <(rmse "$2" "$3")
  printf '| %s | %s | %s |\n' "$1" "$pos" "$yaw"
}

for seed in $SEEDS; do
  L="$OUT/three_$seed"
  "$B" simulate --scenario three_drone --seed "$seed" --out "$L" > /dev/null
  echo "## three_drone, seed $seed (rate $RATE)"
  echo "| run | position RMSE [m] | yaw RMSE [deg] |"
  echo "|---|---|---|"
  "$B" run --log "$L" --config "$OUT/noloss.yaml" --out "$OUT/run_noloss_$seed" > /dev/null
  row "run, no loss" "$L" "$OUT/run_noloss_$seed"
  "$B" swarm --log "$L" --config "$OUT/noloss.yaml" --rate "$RATE" --quiet \
    --out "$OUT/swarm_noloss_$seed"
  row "swarm (loopback), no loss" "$L" "$OUT/swarm_noloss_$seed"
  "$B" run --log "$L" --config "$OUT/loss30.yaml" --out "$OUT/run_loss30_$seed" > /dev/null
  row "run, 30% loss" "$L" "$OUT/run_loss30_$seed"
  "$B" swarm --log "$L" --config "$OUT/loss30.yaml" --rate "$RATE" --quiet \
    --out "$OUT/swarm_lo_loss30_$seed"
  row "swarm (loopback, receive-path loss), 30% loss" "$L" "$OUT/swarm_lo_loss30_$seed"
  if [ "$NETNS" = 1 ]; then
    "$B" swarm --log "$L" --config "$OUT/loss30.yaml" --rate "$RATE" --quiet --netns \
      --out "$OUT/swarm_ns_loss30_$seed"
    row "swarm (namespaces, nftables loss), 30% loss" "$L" "$OUT/swarm_ns_loss30_$seed"
    "$B" swarm --log "$L" --config "$OUT/noloss.yaml" --rate "$RATE" --quiet --netns \
      --out "$OUT/swarm_ns_noloss_$seed"
    row "swarm (namespaces), no loss" "$L" "$OUT/swarm_ns_noloss_$seed"
  fi
  echo
done

seed=$(echo "$SEEDS" | awk '{print $1}')
L="$OUT/three_$seed"
echo "## Loss and bytes per link (seed $seed)"
$PY - "$OUT" "$seed" "$NETNS" <<'EOF'
import json, sys
out, seed, netns = sys.argv[1], sys.argv[2], sys.argv[3] == "1"
def nodes(name):
    return json.load(open(f"{out}/{name}_{seed}/swarm.json"))
for name, key in [("swarm_lo_loss30", "stage_lost")] + ([("swarm_ns_loss30", "seq_gaps")] if netns else []):
    j = nodes(name)
    lost = sent = 0
    for n in j["nodes"]:
        for s in n["stats"]["receive"]["senders"].values():
            lost += s[key]; sent += s["packets"] + s["seq_gaps"]
    print(f"- {name}: {lost}/{sent} packets lost on the links = {100 * lost / sent:.1f}%")
j = nodes("swarm_noloss")
for n in j["nodes"]:
    s = n["stats"]
    dur = s["last_t"] - s["first_t"]
    print(f"- drone {n['drone']}: {s['packets_sent']} packets, {s['bytes_sent']} payload bytes "
          f"({s['bytes_sent'] / s['packets_sent']:.1f} B/packet, {s['bytes_sent'] / dur:.0f} B/s "
          f"= {8e-3 * s['bytes_sent'] / dur:.1f} kbit/s over {dur:.1f} s)")
if netns:
    j = nodes("swarm_ns_noloss")
    for d, w in j["wire"].items():
        print(f"- drone {d} on the wire (IP+UDP+RTPS, discovery included): {w['tx_packets']} packets, "
              f"{w['tx_bytes']} bytes = {w['tx_bytes_per_log_s']:.0f} B/s = "
              f"{8e-3 * w['tx_bytes_per_log_s']:.1f} kbit/s, {w['tx_bytes'] / w['tx_packets']:.1f} B/packet")
EOF
echo

echo "## Kill drone 1 at 10 s, restart 30 s later (seed $seed)"
"$B" swarm --log "$L" --config "$OUT/kill.yaml" --rate "$RATE" --quiet --kill 1@10 \
  --restart-after 30 --out "$OUT/swarm_kill_$seed"
$PY -c "import json,sys; j=json.load(open(sys.argv[1])); print(json.dumps({'timeline': j['timeline'], 'failures': j['failures']}, indent=1))" \
  "$OUT/swarm_kill_$seed/swarm.json"
row "swarm with the kill" "$L" "$OUT/swarm_kill_$seed"
echo

echo "## Compute slowdown at real time (rate 1, seed $seed)"
echo "| slowdown | position RMSE [m] | yaw RMSE [deg] | late ticks | longest solve (wall, ms) |"
echo "|---|---|---|---|---|"
for f in ${SLOWDOWNS:-1 10 50}; do
  "$B" swarm --log "$L" --config "$OUT/noloss.yaml" --rate 1 --quiet --compute-slowdown "$f" \
    --out "$OUT/swarm_slow${f}_$seed"
  read -r pos yaw < <(rmse "$L" "$OUT/swarm_slow${f}_$seed")
  $PY -c "
import json,sys
j=json.load(open(sys.argv[1]))
late=sum(n['stats']['late_ticks'] for n in j['nodes']); ticks=sum(n['stats']['ticks']+n['stats']['late_ticks'] for n in j['nodes'])
mx=max(n['stats']['solve_wall_ms_max'] for n in j['nodes'])
print(f'| {sys.argv[2]} | {sys.argv[3]} | {sys.argv[4]} | {100*late/ticks:.1f}% | {mx:.1f} |')" \
    "$OUT/swarm_slow${f}_$seed/swarm.json" "$f" "$pos" "$yaw"
done
