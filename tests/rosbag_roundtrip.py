#!/usr/bin/python3
"""A swarm log → a ROS 1 bag written with ROS's own Python library (as a
recording would be), and the comparison of a log imported back from it with
the original. For tests/outputs_test.sh.

    rosbag_roundtrip.py write LOG BAG TOPICS_YAML   # bag + the topics.yaml to import it
    rosbag_roundtrip.py compare LOG IMPORTED_LOG

Messages: VIO as nav_msgs/Odometry (twist in the child frame, as nav_msgs
says), ground truth as geometry_msgs/PoseStamped, each ordered pair's ranges
as sensor_msgs/Range, each observer's detections of each target as
geometry_msgs/PointStamped. Stamps are Unix-like (log t + 1.7e9 s).
"""
import csv
import math
import os
import sys

OFFSET = 1.7e9


def set_pose(pose, r):
    """geometry_msgs/Pose from a log row's x, y, z, qx, qy, qz, qw; returns the orientation."""
    p, q = pose.position, pose.orientation
    p.x, p.y, p.z = float(r["x"]), float(r["y"]), float(r["z"])
    q.x, q.y, q.z, q.w = (float(r[c]) for c in ("qx", "qy", "qz", "qw"))
    return q


def rows(log, name):
    path = os.path.join(log, name)
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [{k.strip(): v.strip() for k, v in r.items()} for r in csv.DictReader(f)]


def rotate_inverse(q, v):
    """R(q)ᵀ·v for q = (x, y, z, w)."""
    x, y, z, w = q
    R = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return [sum(R[k][i] * v[k] for k in range(3)) for i in range(3)]


def write(log, bag_path, topics_path):
    import rosbag
    import rospy
    from geometry_msgs.msg import PointStamped, PoseStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Range

    def stamp(t):
        return rospy.Time.from_sec(float(t) + OFFSET)

    vio_topics, gt_topics, range_topics, det_topics = set(), set(), set(), set()
    with rosbag.Bag(bag_path, "w") as bag:
        def put(topics, entry, m):
            """Writes m on entry[0] and remembers the entry for topics.yaml."""
            topics.add(entry)
            bag.write(entry[0], m, m.header.stamp)

        for r in rows(log, "vio.csv"):
            m = Odometry()
            m.header.stamp = stamp(r["t"])
            m.header.frame_id = f"drone{r['drone']}/vio"
            q = set_pose(m.pose.pose, r)
            vb = rotate_inverse((q.x, q.y, q.z, q.w), [float(r[c]) for c in ("vx", "vy", "vz")])
            m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z = vb
            put(vio_topics, (f"/drone{r['drone']}/odometry", r["drone"]), m)
        for r in rows(log, "groundtruth.csv"):
            m = PoseStamped()
            m.header.stamp = stamp(r["t"])
            set_pose(m.pose, r)
            put(gt_topics, (f"/mocap/drone{r['drone']}/pose", r["drone"]), m)
        for r in rows(log, "uwb.csv"):
            m = Range()
            m.header.stamp = stamp(r["t"])
            m.radiation_type = 2  # not infrared or ultrasound
            m.min_range, m.max_range, m.range = 0.0, 200.0, float(r["range_m"])
            put(range_topics, (f"/uwb/range_{r['from']}_{r['to']}", r["from"], r["to"]), m)
        for r in rows(log, "detections.csv"):
            m = PointStamped()
            m.header.stamp = stamp(r["t"])
            m.point.x, m.point.y, m.point.z = float(r["x"]), float(r["y"]), float(r["z"])
            topic = f"/drone{r['observer']}/detections/{r['target'].replace('-', 'm')}"
            put(det_topics, (topic, r["observer"], r["target"]), m)
    # The log's meta.yaml (camera, antennas, range calibration, noise) goes
    # with the bag, as `meta:` of topics.yaml: detections.csv is in the frame
    # it names, and so are the PointStamped messages.
    meta = os.path.join(os.path.dirname(os.path.abspath(topics_path)), "flight_meta.yaml")
    with open(os.path.join(log, "meta.yaml")) as src, open(meta, "w") as dst:
        dst.write(src.read())
    with open(topics_path, "w") as f:
        f.write("# written by tests/rosbag_roundtrip.py\nmeta: flight_meta.yaml\nvio:\n")
        f.writelines(f"  - {{topic: {t}, drone: {d}}}\n" for t, d in sorted(vio_topics))
        if gt_topics:
            f.write("groundtruth:\n")
            f.writelines(f"  - {{topic: {t}, drone: {d}}}\n" for t, d in sorted(gt_topics))
        if range_topics:
            f.write("ranges:\n")
            f.writelines(f"  - {{topic: {t}, from: {a}, to: {b}}}\n" for t, a, b in sorted(range_topics))
        if det_topics:
            f.write("detections:\n")
            f.writelines(f"  - {{topic: {t}, observer: {o}, target: {g}, sigma_depth_m: 0.1, "
                         f"sigma_bearing_rad: 0.02}}\n" for t, o, g in sorted(det_topics))
    print(f"wrote {bag_path} and {topics_path}")


def compare_stream(a_log, b_log, name, key_cols, value_cols, tol):
    a, b = rows(a_log, name), rows(b_log, name)
    if len(a) != len(b):
        sys.exit(f"FAIL: {name}: {len(a)} rows in the log, {len(b)} imported")
    t0a = min((float(r["t"]) for r in rows(a_log, "vio.csv")), default=0.0)
    t0b = min((float(r["t"]) for r in rows(b_log, "vio.csv")), default=0.0)
    # Each sender's rows in time order (times agree to ~1e-7 s, not bit for bit).
    def ordered(rs, t0):
        return sorted(rs, key=lambda r: tuple(int(r[c]) for c in key_cols) + (float(r["t"]) - t0,))
    worst = 0.0
    for ra, rb in zip(ordered(a, t0a), ordered(b, t0b)):
        dt = abs((float(ra["t"]) - t0a) - (float(rb["t"]) - t0b))
        if dt > 1e-6 or any(ra[c] != rb[c] for c in key_cols):
            sys.exit(f"FAIL: {name}: row {ra} imported as {rb}")
        for c in value_cols:
            d = abs(float(ra[c]) - float(rb[c]))
            worst = max(worst, d)
            if d > tol * max(1.0, abs(float(ra[c]))):
                sys.exit(f"FAIL: {name}: column {c}: {ra[c]} imported as {rb[c]}")
    print(f"{name}: {len(a)} rows agree (largest difference {worst:.3g})")


def compare(a_log, b_log):
    pose = ["x", "y", "z", "qx", "qy", "qz", "qw"]
    compare_stream(a_log, b_log, "vio.csv", ["drone"], pose + ["vx", "vy", "vz"], 1e-9)
    compare_stream(a_log, b_log, "groundtruth.csv", ["drone"], pose, 1e-12)
    compare_stream(a_log, b_log, "uwb.csv", ["from", "to"], ["range_m"], 1e-6)  # float32
    # Detections come back through the yaw-aligned frame (camera → memory → camera): to rounding.
    compare_stream(a_log, b_log, "detections.csv", ["observer", "target"], ["x", "y", "z"], 1e-9)
    print("rosbag round trip ok")


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "write":
        write(*sys.argv[2:])
    elif len(sys.argv) == 4 and sys.argv[1] == "compare":
        compare(*sys.argv[2:])
    else:
        sys.exit(__doc__)
