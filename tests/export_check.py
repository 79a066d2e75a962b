#!/usr/bin/python3
"""Independent check of `swarmfuse export`: reads the exported TUM and KITTI
files (and the ROS bag, with ROS's own Python reader, when given) the way evo
reads them, computes evo's APE and RPE with evo's definitions, and compares
them with `swarmfuse eval --json`, pair by pair. Standard library only (plus
python3-rosbag for --bag).

    export_check.py --metrics M.json --errors E.csv --tum DIR --kitti DIR \
        [--bag BAG] [--rpe-delta D]

evo itself is not installable here (no PyPI); this script follows evo 1.x:
file_interface.read_tum_trajectory_file / read_kitti_poses_file,
sync.associate_trajectories (max_diff 0.01 s), metrics.APE (trans_part,
angle_deg) and metrics.RPE (delta in m, consecutive pairs, pairs from the
reference). Exits 1 on any mismatch.
"""
import argparse
import csv
import json
import math
import os
import sys

POS_TOL = 1e-9  # m: the files print doubles in round-trip form
ANG_TOL = 1e-7  # deg


def fail(msg):
    print(f"FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def numbers(path, columns):
    rows = []
    with open(path) as f:
        for no, line in enumerate(f, 1):
            if not line.strip() or line.startswith("#"):
                continue
            fields = line.split()
            if len(fields) != columns:
                fail(f"{path}:{no}: {len(fields)} columns, expected {columns}")
            try:
                rows.append([float(x) for x in fields])
            except ValueError:
                fail(f"{path}:{no}: not numbers: {line!r}")
    return rows


def quat_to_matrix(qx, qy, qz, qw):
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if abs(n - 1) > 1e-9:
        fail(f"quaternion norm {n}")
    x, y, z, w = qx / n, qy / n, qz / n, qw / n
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def se3(R, t):
    return [R[0] + [t[0]], R[1] + [t[1]], R[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]


def read_tum(path):
    """[(stamp, 4x4)]: 'timestamp tx ty tz qx qy qz qw' per line."""
    out = []
    for r in numbers(path, 8):
        out.append((r[0], se3(quat_to_matrix(*r[4:8]), r[1:4])))
    return out


def read_kitti(path, times_path):
    poses = numbers(path, 12)
    times = [r[0] for r in numbers(times_path, 1)]
    if len(times) != len(poses):
        fail(f"{times_path}: {len(times)} stamps for {len(poses)} poses")
    out = []
    for t, r in zip(times, poses):
        R = [r[0:3], r[4:7], r[8:11]]
        out.append((t, se3(R, [r[3], r[7], r[11]])))
    return out


def mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def inv(T):
    R = [[T[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(R[i][k] * T[k][3] for k in range(3)) for i in range(3)]
    return se3(R, t)


def relative(a, b):
    """evo's lie.relative_se3: a⁻¹·b."""
    return mul(inv(a), b)


def angle_deg(T):
    """Rotation angle of T's rotation, well conditioned near 0."""
    R = T
    s = math.sqrt((R[2][1] - R[1][2]) ** 2 + (R[0][2] - R[2][0]) ** 2 + (R[1][0] - R[0][1]) ** 2)
    c = R[0][0] + R[1][1] + R[2][2] - 1
    return math.degrees(math.atan2(s, c))


def trans_norm(T):
    return math.sqrt(T[0][3] ** 2 + T[1][3] ** 2 + T[2][3] ** 2)


def associate(ref, est, max_diff=0.01):
    """sync.associate_trajectories: each estimate stamp to the nearest reference stamp."""
    rs = [t for t, _ in ref]
    pairs = []
    j = 0
    for t, P in est:
        while j + 1 < len(rs) and abs(rs[j + 1] - t) <= abs(rs[j] - t):
            j += 1
        if abs(rs[j] - t) < max_diff:
            pairs.append((ref[j][1], P))
    return pairs


def stats(errors):
    n = len(errors)
    if n == 0:
        return {"n": 0, "rmse": 0.0, "mean": 0.0, "median": 0.0, "std": 0.0, "min": 0.0, "max": 0.0}
    mean = sum(errors) / n
    s = sorted(errors)
    median = s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])
    return {"n": n, "rmse": math.sqrt(sum(e * e for e in errors) / n), "mean": mean,
            "median": median, "std": math.sqrt(sum((e - mean) ** 2 for e in errors) / n),
            "min": s[0], "max": s[-1]}


def ape(pairs):
    pos = [math.dist([Q[i][3] for i in range(3)], [P[i][3] for i in range(3)]) for Q, P in pairs]
    ang = [angle_deg(relative(P, Q)) for Q, P in pairs]
    return stats(pos), stats(ang)


def rpe(pairs, delta):
    """RPE, delta in metres of the reference path, consecutive pairs (evo filters.py)."""
    ids, path = [], 0.0
    prev = pairs[0][0]
    for i, (Q, _) in enumerate(pairs):
        path += math.dist([Q[k][3] for k in range(3)], [prev[k][3] for k in range(3)])
        prev = Q
        if path >= delta:
            ids.append(i)
            path = 0.0
    pos, ang = [], []
    for i, j in zip(ids, ids[1:]):
        E = relative(relative(pairs[i][0], pairs[j][0]), relative(pairs[i][1], pairs[j][1]))
        pos.append(trans_norm(E))
        ang.append(angle_deg(E))
    return stats(pos), stats(ang)


def read_bag(path):
    import rosbag  # python3-rosbag: ROS's own reader, independent of ours
    tracks = {}
    with rosbag.Bag(path) as bag:
        for topic, msg, t in bag.read_messages():
            if msg._type != "nav_msgs/Odometry":
                fail(f"{path}: {topic} is {msg._type}")
            if msg.header.stamp != t:
                fail(f"{path}: {topic}: header stamp differs from the bag time")
            p, q = msg.pose.pose.position, msg.pose.pose.orientation
            tracks.setdefault(topic, []).append(
                (msg.header.stamp.to_sec(), se3(quat_to_matrix(q.x, q.y, q.z, q.w), [p.x, p.y, p.z])))
    return tracks


def close(a, b, tol):
    return abs(a - b) <= tol * max(1.0, abs(b))


def check_pair(pj, args, errors_by_pair, bag):
    k, i = pj["observer"], pj["target"]
    row = {"pair": f"{k}→{i}", "n": pj["n"], "eval": pj["rmse_pos_m"], "eval_yaw": pj["rmse_yaw_deg"]}
    tum_ref = read_tum(os.path.join(args.tum, f"gt_{k}_{i}.tum"))
    tum_est = read_tum(os.path.join(args.tum, f"est_{k}_{i}.tum"))
    kitti_ref = read_kitti(os.path.join(args.kitti, f"gt_{k}_{i}.kitti"),
                           os.path.join(args.kitti, f"times_{k}_{i}.txt"))
    kitti_est = read_kitti(os.path.join(args.kitti, f"est_{k}_{i}.kitti"),
                           os.path.join(args.kitti, f"times_{k}_{i}.txt"))
    sources = {"tum": associate(tum_ref, tum_est), "kitti": list(zip(
        [P for _, P in kitti_ref], [P for _, P in kitti_est]))}
    if bag is not None:
        ref = bag.get(f"/swarmfuse/drone_{k}/truth/drone_{i}", [])
        est = bag.get(f"/swarmfuse/drone_{k}/realtime/drone_{i}", [])
        sources["bag"] = associate(ref, est)
    for name, pairs in sources.items():
        if len(pairs) != pj["n"]:
            fail(f"{name} {k}→{i}: {len(pairs)} associated poses, eval scored {pj['n']}")
        pos, ang = ape(pairs)
        row[name] = pos["rmse"]
        row[name + "_yaw"] = ang["rmse"]
        for key in ("rmse", "mean", "median", "std", "min", "max"):
            if not close(pos[key], pj["ape_pos_m"][key], POS_TOL):
                fail(f"{name} {k}→{i}: APE {key} {pos[key]!r} != eval {pj['ape_pos_m'][key]!r}")
        if not close(pos["rmse"], pj["rmse_pos_m"], POS_TOL):
            fail(f"{name} {k}→{i}: APE RMSE {pos['rmse']!r} != eval rmse_pos_m {pj['rmse_pos_m']!r}")
        if not close(ang["rmse"], pj["rmse_yaw_deg"], ANG_TOL):
            fail(f"{name} {k}→{i}: angle RMSE {ang['rmse']!r} != eval {pj['rmse_yaw_deg']!r}")
        rp, ra = rpe(pairs, args.rpe_delta)
        row[name + "_rpe"] = rp["rmse"]
        if rp["n"] != pj["rpe_pos_m"]["n"] or not close(rp["rmse"], pj["rpe_pos_m"]["rmse"], POS_TOL) \
                or not close(ra["rmse"], pj["rpe_yaw_deg"]["rmse"], ANG_TOL):
            fail(f"{name} {k}→{i}: RPE ({rp['n']}, {rp['rmse']!r}, {ra['rmse']!r}) != eval "
                 f"({pj['rpe_pos_m']['n']}, {pj['rpe_pos_m']['rmse']!r}, "
                 f"{pj['rpe_yaw_deg']['rmse']!r})")
    e = errors_by_pair.get((k, i), [])
    if len(e) != pj["n"] or not close(math.sqrt(sum(x * x for x in e) / len(e)), pj["rmse_pos_m"],
                                      POS_TOL):
        fail(f"errors CSV {k}→{i}: {len(e)} rows or RMSE differ from eval")
    row["eval_rpe"] = pj["rpe_pos_m"]["rmse"]
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--metrics", required=True)
    ap.add_argument("--errors", required=True)
    ap.add_argument("--tum", required=True)
    ap.add_argument("--kitti", required=True)
    ap.add_argument("--bag")
    ap.add_argument("--rpe-delta", type=float, default=1.0)
    args = ap.parse_args()
    with open(args.metrics) as f:
        metrics = json.load(f)
    if metrics.get("rpe_delta_m") != args.rpe_delta:
        fail(f"metrics rpe_delta_m {metrics.get('rpe_delta_m')} != --rpe-delta {args.rpe_delta}")
    errors_by_pair = {}
    with open(args.errors) as f:
        for r in csv.DictReader(f):
            if r["stream"] == "realtime":
                errors_by_pair.setdefault((int(r["observer"]), int(r["target"])), []).append(
                    float(r["err_pos_m"]))
    bag = read_bag(args.bag) if args.bag else None
    rows = [check_pair(pj, args, errors_by_pair, bag) for pj in metrics["pairs"] if pj["n"] > 0]
    if not rows:
        fail("no scored pair")
    cols = ["tum", "kitti"] + (["bag"] if bag is not None else [])
    print("pair    n      | APE RMSE [m]: eval     " + "  ".join(f"{c:>10}" for c in cols) +
          " | yaw [deg]: eval  " + "  ".join(f"{c:>8}" for c in cols) +
          f" | RPE/{args.rpe_delta:g} m: eval  " + "  ".join(f"{c:>8}" for c in cols))
    for r in rows:
        print(f"{r['pair']:<7} {r['n']:<6} | {r['eval']:18.9f} " +
              "  ".join(f"{r[c]:10.9f}" for c in cols) + f" | {r['eval_yaw']:15.6f} " +
              "  ".join(f"{r[c + '_yaw']:8.6f}" for c in cols) + f" | {r['eval_rpe']:14.6f} " +
              "  ".join(f"{r[c + '_rpe']:8.6f}" for c in cols))
    print(f"export check ok: {len(rows)} pairs, {', '.join(cols)} agree with eval")


if __name__ == "__main__":
    main()
