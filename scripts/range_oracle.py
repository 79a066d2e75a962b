#!/usr/bin/python3
"""Copy a swarm log with its UWB ranges rewritten from the ground truth.

A diagnostic of how much of an estimator's error its ranges cause: run
`swarmfuse run` + `swarmfuse eval` on the copy and compare with the log as it
is. Every mode uses the ground truth, so no figure from a copy is a result.

  exact     each range is the true antenna-to-antenna distance (std_m 0.02)
  gauss S   the true distance plus N(0, S²) noise (std_m S; seed 7)
  inliers E the log's own ranges, without those more than E m off the truth

Usage: range_oracle.py LOG OUT MODE [VALUE]
The true distance uses each drone's pose (interpolated in groundtruth.csv)
and the antenna lever arms of meta.yaml (docs/log-format.md).
"""
import csv
import random
import shutil
import sys

import numpy as np
import yaml


def rotation(q):
    x, y, z, w = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


class Truth:
    def __init__(self, log):
        rows = {}
        with open(f"{log}/groundtruth.csv") as f:
            for r in csv.DictReader(f):
                rows.setdefault(int(r["drone"]), []).append(
                    [float(r[k]) for k in ("t", "x", "y", "z", "qx", "qy", "qz", "qw")])
        self.rows = {d: np.array(v) for d, v in rows.items()}
        with open(f"{log}/meta.yaml") as f:
            meta = yaml.safe_load(f) or {}
        self.arms = {int(d): np.array(a) for d, a in (meta.get("antennas") or {}).items()}

    def antenna(self, drone, index, t):
        g = self.rows[drone]
        i = min(max(int(np.searchsorted(g[:, 0], t)), 1), len(g) - 1)
        a = (t - g[i - 1, 0]) / (g[i, 0] - g[i - 1, 0])
        v = g[i - 1] + (g[i] - g[i - 1]) * a
        arms = self.arms.get(drone)
        arm = arms[index] if arms is not None and index >= 0 else np.zeros(3)
        return v[1:4] + rotation(v[4:8]) @ arm

    def distance(self, r):
        t = float(r["t"])
        a = self.antenna(int(r["from"]), int(r["from_antenna"] or -1), t)
        b = self.antenna(int(r["to"]), int(r["to_antenna"] or -1), t)
        return float(np.linalg.norm(a - b))


def main():
    if len(sys.argv) < 4 or sys.argv[3] not in ("exact", "gauss", "inliers"):
        sys.exit(__doc__)
    log, out, mode = sys.argv[1:4]
    value = float(sys.argv[4]) if len(sys.argv) > 4 else 0.0
    truth = Truth(log)
    shutil.copytree(log, out)
    with open(f"{log}/uwb.csv") as f:
        rows = list(csv.DictReader(f))
    rng = random.Random(7)
    kept = []
    for r in rows:
        d = truth.distance(r)
        if mode == "exact":
            r["range_m"], r["std_m"] = repr(d), "0.02"
        elif mode == "gauss":
            r["range_m"], r["std_m"] = repr(d + rng.gauss(0.0, value)), repr(value)
        elif abs(float(r["range_m"]) - d) > value:
            continue
        kept.append(r)
    with open(f"{out}/uwb.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) if rows else [])
        w.writeheader()
        w.writerows(kept)
    print(f"{out}: {len(kept)} of {len(rows)} ranges ({mode})")


if __name__ == "__main__":
    main()
