# MURP-like geometry (Fishberg et al., RA-L 2024; docs/datasets.md): three
# agents in a room, agent 1 high (1.75 m), agents 2 and 3 low (0.5 m), mean
# UWB ranges at 1 Hz, no detections. Halfway through, agent 3 climbs 0.5 m and
# stays there: the case where range-only estimators lose the z mirror
# (issue 18 §4). Run with
#   swarmfuse simulate --scenario sim/scenarios/murp_height_change.yaml --out /tmp/hc
name: murp_height_change
seed: 1
limits: {max_velocity: 0.8, max_acceleration: 0.8}
final_hover_s: 4
drones:
  - id: 1
    start: [0, 0, 1.75]
    yaw: {mode: constant, heading_deg: 30}
    waypoints:
      - {p: [1.0, 0.5, 1.75], hover_s: 6}
      - {p: [0.5, -1.0, 1.75], hover_s: 6}
      - {p: [-0.8, 0.2, 1.75], hover_s: 6}
      - {p: [0.6, 1.0, 1.75], hover_s: 6}
      - {p: [0, 0, 1.75], hover_s: 6}
  - id: 2
    start: [2.5, 1.5, 0.5]
    yaw: {mode: face_drone, drone: 1}
    waypoints:
      - [-2.5, 2.0, 0.5]
      - [-2.0, -2.5, 0.5]
      - [2.5, -2.0, 0.5]
      - [2.0, 2.5, 0.5]
      - [-2.5, 1.5, 0.5]
      - [-1.5, -2.5, 0.5]
      - [2.5, -1.5, 0.5]
      - [2.5, 1.5, 0.5]
  - id: 3
    start: [-2.5, -1.5, 0.5]
    yaw: {mode: face_point, point: [0, 0]}
    waypoints:
      - [2.0, -2.5, 0.5]
      - [2.5, 2.0, 0.5]
      - [-2.0, 2.5, 0.5]
      - {p: [-2.5, -1.5, 0.5], hover_s: 2}
      - {p: [-2.5, -1.5, 1.0], hover_s: 2}   # the climb: +0.5 m
      - [2.0, -2.5, 1.0]
      - [2.5, 2.0, 1.0]
      - [-2.0, 2.5, 1.0]
      - [-2.5, -1.5, 1.0]
sensors:
  uwb:
    rate_hz: 1
    noise_std_m: 0.09
  detection:
    enabled: false
