#!/usr/bin/env python3
"""Regenerates the broken logs, one directory per case, from one valid base.

Each case changes one thing; io/log_reader_test.cc lists the error each case
must produce (file, line, column). Run from this directory after editing."""
import os
import shutil

HERE = os.path.dirname(os.path.abspath(__file__))

BASE = {
    "meta.yaml": """format_version: 1
drones: [0, 1]
detection_frame: yaw_aligned_body
antennas:
  1: [[0, 0, 0.1], [0.1, 0, 0]]
provenance:
  kind: simulated
  scenario: broken_logs
  seed: 1
  software_version: 0.1.0
""",
    "vio.csv": """t,drone,x,y,z,qx,qy,qz,qw,vx,vy,vz
0,0,0,0,1,0,0,0,1,0,0,0
0,1,2,0,1,0,0,0,1,0,0,0
0.1,0,0.1,0,1,0,0,0,1,1,0,0
0.1,1,2.1,0,1,0,0,0,1,1,0,0
0.2,0,0.2,0,1,0,0,0,1,1,0,0
0.2,1,2.2,0,1,0,0,0,1,1,0,0
""",
    "groundtruth.csv": """t,drone,x,y,z,qx,qy,qz,qw
0,0,0,0,1,0,0,0,1
0,1,2,0,1,0,0,0,1
0.1,0,0.1,0,1,0,0,0,1
0.1,1,2.1,0,1,0,0,0,1
""",
    "uwb.csv": """t,from,to,range_m,std_m,from_antenna,to_antenna
0.05,0,1,2.01,0.1,0,1
0.15,1,0,2.02,0.1,0,0
0.25,0,1,2.03,,0,0
""",
    "detections.csv": """t,observer,target,x,y,z,c_xx,c_xy,c_xz,c_yy,c_yz,c_zz
0.1,0,1,2,0,0,0.01,0,0,0.01,0,0.01
0.15,1,-1,-2,0,0,0.01,0,0,0.01,0,0.01
""",
}


def replace_line(text, line, new):
    lines = text.split("\n")
    lines[line - 1] = new
    return "\n".join(lines)


def insert_line(text, before, new):
    lines = text.split("\n")
    lines.insert(before - 1, new)
    return "\n".join(lines)


# case name -> {file: new content or None to delete}
CASES = {
    "missing_meta": {"meta.yaml": None},
    "missing_vio": {"vio.csv": None},
    "missing_column": {"vio.csv": BASE["vio.csv"].replace(",qw,", ",w,", 1)},
    "non_numeric": {"vio.csv": replace_line(BASE["vio.csv"], 4, "0.1,0,abc,0,1,0,0,0,1,1,0,0")},
    "nan_value": {"uwb.csv": replace_line(BASE["uwb.csv"], 3, "0.15,1,0,nan,0.1,0,0")},
    "inf_value": {"detections.csv": replace_line(BASE["detections.csv"], 2,
                                                 "0.1,0,1,2,0,inf,0.01,0,0,0.01,0,0.01")},
    "non_integer_id": {"vio.csv": replace_line(BASE["vio.csv"], 3, "0,1.5,2,0,1,0,0,0,1,0,0,0")},
    "unknown_drone": {"uwb.csv": replace_line(BASE["uwb.csv"], 4, "0.25,0,7,2.03,,0,0")},
    "unknown_target": {"detections.csv": replace_line(BASE["detections.csv"], 3,
                                                      "0.15,1,-2,-2,0,0,0.01,0,0,0.01,0,0.01")},
    # Drone 0 goes back at line 6 while drone 1 interleaves correctly.
    "time_backwards_vio": {"vio.csv": replace_line(BASE["vio.csv"], 6,
                                                   "0.05,0,0.2,0,1,0,0,0,1,1,0,0")},
    "time_backwards_groundtruth": {"groundtruth.csv": replace_line(
        BASE["groundtruth.csv"], 5, "0.1,1,2.1,0,1,0,0,0,1\n0.09,1,2.1,0,1,0,0,0,1")},
    # Per sender: drone 0 at 0.1 after its 0.25 (line 4) is backwards.
    "time_backwards_uwb": {"uwb.csv": BASE["uwb.csv"] + "0.1,0,1,2.0,0.1,0,0\n"},
    "time_backwards_detections": {"detections.csv": BASE["detections.csv"] +
                                  "0.05,0,1,2,0,0,0.01,0,0,0.01,0,0.01\n"},
    "duplicate_column": {"vio.csv": BASE["vio.csv"].replace("vx,vy,vz", "vx,vy,x", 1)},
    "second_header": {"uwb.csv": insert_line(BASE["uwb.csv"], 3,
                                             "t,from,to,range_m,std_m,from_antenna,to_antenna")},
    "empty_file": {"uwb.csv": ""},
    "truncated_last_line": {"vio.csv": BASE["vio.csv"] + "0.3,0,0.3,0,1,0"},
    "truncated_line": {"vio.csv": replace_line(BASE["vio.csv"], 5, "0.1,1,2.1,0,1,0,0")},
    "extra_field": {"uwb.csv": replace_line(BASE["uwb.csv"], 2, "0.05,0,1,2.01,0.1,0,1,9")},
    "bad_yaml": {"meta.yaml": BASE["meta.yaml"].replace("[[0, 0, 0.1], [0.1, 0, 0]]",
                                                        "[[0, 0, 0.1], [0.1, 0, 0]")},
    "bad_meta_value": {"meta.yaml": BASE["meta.yaml"].replace(
        "  1: [[0, 0, 0.1], [0.1, 0, 0]]", "  1: [[0, 0, 0.1], [0.1, zero, 0]]")},
    "meta_unknown_frame": {"meta.yaml": BASE["meta.yaml"].replace("yaw_aligned_body", "world")},
    "meta_missing_drones": {"meta.yaml": BASE["meta.yaml"].replace("drones: [0, 1]\n", "")},
    "meta_future_version": {"meta.yaml": BASE["meta.yaml"].replace("format_version: 1",
                                                                   "format_version: 99")},
    "empty_meta": {"meta.yaml": ""},
    "meta_duplicate_key": {"meta.yaml": BASE["meta.yaml"] + "detection_frame: camera\n"},
    "bad_quaternion": {"vio.csv": replace_line(BASE["vio.csv"], 7,
                                               "0.2,1,2.2,0,1,0,0,0.5,0.5,1,0,0")},
    "negative_range": {"uwb.csv": replace_line(BASE["uwb.csv"], 3, "0.15,1,0,-0.5,0.1,0,0")},
    "self_range": {"uwb.csv": replace_line(BASE["uwb.csv"], 3, "0.15,1,1,2.02,0.1,0,0")},
    "bad_antenna": {"uwb.csv": replace_line(BASE["uwb.csv"], 2, "0.05,0,1,2.01,0.1,1,0")},
    "non_pd_covariance": {"detections.csv": replace_line(
        BASE["detections.csv"], 3, "0.15,1,-1,-2,0,0,0.01,0.02,0,0.01,0,0.01")},
    "cov_and_sigmas": {"detections.csv":
                       "t,observer,target,x,y,z,c_xx,c_xy,c_xz,c_yy,c_yz,c_zz,sigma_depth_m,"
                       "sigma_bearing_rad\n0.1,0,1,2,0,0,0.01,0,0,0.01,0,0.01,0.1,0.01\n"},
    "bad_sigma": {"detections.csv": "t,observer,target,x,y,z,sigma_depth_m,sigma_bearing_rad\n"
                                    "0.1,0,1,2,0,0,0.1,0.01\n0.15,1,0,-2,0,0,0.1,0\n"},
    "partial_bbox": {"detections.csv": "t,observer,target,x,y,z,c_xx,c_xy,c_xz,c_yy,c_yz,c_zz,"
                                       "u,v,w,h\n0.1,0,1,2,0,0,0.01,0,0,0.01,0,0.01,1,2,,\n"},
    "camera_frame_no_vio": {
        "meta.yaml": BASE["meta.yaml"].replace("yaw_aligned_body", "camera") +
        "camera: {fx: 400, fy: 400, cx: 320, cy: 240, width: 640, height: 480,\n"
        "         p_body_camera: [0.1, 0, 0], q_body_camera: [-0.5, 0.5, -0.5, 0.5]}\n",
        "detections.csv": BASE["detections.csv"].replace("0.15,1,-1,-2,0,0", "0.5,1,-1,0,0,2")},
    "camera_frame_no_camera": {"meta.yaml": BASE["meta.yaml"].replace("yaw_aligned_body",
                                                                      "camera")},
    # The probe's cases (issue 16): values `check` used to pass that then
    # aborted or hung `run`.
    "vio_huge_coordinate": {"vio.csv": replace_line(BASE["vio.csv"], 4,
                                                    "0.1,0,1e300,0,1,0,0,0,1,1,0,0")},
    "huge_covariance": {"detections.csv": replace_line(
        BASE["detections.csv"], 2, "0.1,0,1,2,0,0,1e300,0,0,1e300,0,1e300")},
    "tiny_covariance": {"detections.csv": replace_line(
        BASE["detections.csv"], 2, "0.1,0,1,2,0,0,1e-300,0,0,1e-300,0,1e-300")},
    "tiny_range_std": {"uwb.csv": replace_line(BASE["uwb.csv"], 2, "0.05,0,1,2.01,1e-300,0,1")},
    "huge_lever_arm": {"meta.yaml": BASE["meta.yaml"].replace("[[0, 0, 0.1], [0.1, 0, 0]]",
                                                              "[[0, 0, 1e300], [0.1, 0, 0]]")},
    # One stamp far beyond the others, the last of drone 1's stream: the
    # replay stepped at 100 Hz up to it.
    "huge_timestamp": {"vio.csv": replace_line(BASE["vio.csv"], 7,
                                               "1e9,1,2.2,0,1,0,0,0,1,1,0,0")},
    "overflowing_timestamp": {"uwb.csv": replace_line(BASE["uwb.csv"], 4,
                                                      "1e300,0,1,2.03,,0,0")},
    # meta.yaml cut after two lines: the detections' frame is unknown.
    # (The ranges use antenna 0 only: the cut also lost drone 1's antennas.)
    "meta_truncated": {"meta.yaml": "format_version: 1\ndrones: [0, 1]\n",
                       "uwb.csv": replace_line(BASE["uwb.csv"], 2, "0.05,0,1,2.01,0.1,0,0")},
    "meta_frame_typo": {"meta.yaml": BASE["meta.yaml"].replace("detection_frame:",
                                                               "detecton_frame:")},
    # height.csv is optional; when present it is checked like the other streams.
    "height_negative_range": {"height.csv": "t,drone,range_m\n0.0,0,1.02\n0.03,1,0.98\n0.06,0,-0.1\n"},
    "height_time_backwards": {"height.csv":
                              "t,drone,range_m\n0.0,0,1.02\n0.03,1,0.98\n0.06,0,1.01\n0.04,0,1.0\n"},
    "height_unknown_drone": {"height.csv": "t,drone,range_m\n0.0,0,1.02\n0.03,3,0.98\n"},
    "height_bad_std": {"height.csv": "t,drone,range_m,std_m\n0.0,0,1.02,0.02\n0.03,1,0.98,0\n"},
    # Several errors in several files: ValidateLog must list them all.
    "many_errors": {
        "vio.csv": replace_line(replace_line(BASE["vio.csv"], 3, "0,1,2,0,1,0,0,0,1,0,0,x"), 5,
                                "0.1,9,2.1,0,1,0,0,0,1,1,0,0"),
        "uwb.csv": replace_line(BASE["uwb.csv"], 4, "0.25,0,1,-2.03,,0,0"),
        "detections.csv": BASE["detections.csv"].replace("0.01,0,0,0.01,0,0.01\n0.15",
                                                         "0.01,0,0,0.01,0,-0.01\n0.15"),
    },
}


def main():
    for name, changes in CASES.items():
        d = os.path.join(HERE, name)
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        files = dict(BASE)
        files.update(changes)
        for f, text in files.items():
            if text is None:
                continue
            with open(os.path.join(d, f), "w", newline="\n") as out:
                out.write(text)
    print(f"wrote {len(CASES)} cases")


if __name__ == "__main__":
    main()
