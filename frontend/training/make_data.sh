#!/bin/bash
# Renders the detector's training images (frontend/training/README.md) into
# BUILD_DIR/train_data with BUILD_DIR's swarmfuse. Seeds 101-104, 201-204 and
# 601-608 are the training seeds: never evaluate on them.
set -euo pipefail
B=${1:?usage: make_data.sh BUILD_DIR}
S="nice -n 10 $B/apps/swarmfuse"
D=$B/train_data
rm -rf "$D"
mkdir -p "$D"
$S render --quiet --scenario two_drone_aggressive --seed 101 --every 8 --out $D/two_flight
$S render --quiet --scenario three_drone --seed 102 --every 8 --out $D/three_flight
$S render --quiet --scenario five_drone_formation --seed 103 --every 16 --out $D/form_flight
$S render --quiet --scenario five_drone_sequential --seed 104 --every 40 --out $D/seq_flight
$S render --quiet --random-poses --scenario two_drone_aggressive --seed 201 --every 4 --out $D/two_random
$S render --quiet --random-poses --scenario three_drone --seed 202 --every 6 --out $D/three_random
$S render --quiet --random-poses --scenario five_drone_formation --seed 203 --every 20 --out $D/form_random
$S render --quiet --random-poses --scenario five_drone_sequential --seed 204 --every 50 --out $D/seq_random
# More rooms (more drone-like clutter as negatives) and more random views of
# drones turned towards at 2-4 m, for the head-on drones the first model
# scored as low as the clutter; the aggressive flight, whose recall was
# lowest, gets two more folders (607, 608).
$S render --quiet --random-poses --scenario two_drone_aggressive --seed 601 --every 4 --out $D/two_random2
$S render --quiet --random-poses --scenario three_drone --seed 602 --every 6 --out $D/three_random2
$S render --quiet --random-poses --scenario five_drone_formation --seed 603 --every 20 --out $D/form_random2
$S render --quiet --random-poses --scenario five_drone_sequential --seed 604 --every 50 --out $D/seq_random2
$S render --quiet --scenario two_drone_aggressive --seed 605 --every 8 --out $D/two_flight2
$S render --quiet --scenario three_drone --seed 606 --every 8 --out $D/three_flight2
$S render --quiet --scenario two_drone_aggressive --seed 607 --every 4 --out $D/two_flight3
$S render --quiet --random-poses --scenario two_drone_aggressive --seed 608 --every 4 --out $D/two_random3
