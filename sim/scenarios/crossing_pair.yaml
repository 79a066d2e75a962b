# Two alike drones cross in front of a third, over and over: in drone 0's
# image one passes in front of the other (the same bearing, 1.5 m apart in
# depth), where a tracker can jump from one to the other and carry the wrong
# label. The test of the ID matching's correction (apps/frontend_crossing_test.cc).
# Run with
#   swarmfuse simulate --scenario sim/scenarios/crossing_pair.yaml --detections frontend --out /tmp/crossing
name: crossing_pair
seed: 7
limits: {max_velocity: 1.0, max_acceleration: 1.0}
final_hover_s: 2
drones:
  - id: 0
    start: [0, 0, 1.5]
    yaw: {mode: constant, heading_deg: 0}
    waypoints:
      - {p: [0.6, 0.3, 1.5], hover_s: 2}
      - {p: [0, -0.3, 1.6], hover_s: 2}
      - {p: [0.6, 0.3, 1.5], hover_s: 2}
      - {p: [0, 0, 1.5], hover_s: 2}
  - id: 1
    start: [3, -1.8, 1.5]
    yaw: {mode: face_drone, drone: 0}
    waypoints:
      - [3, 1.8, 1.5]
      - [3, -1.8, 1.5]
      - [3, 1.8, 1.5]
      - [3, -1.8, 1.5]
      - [3, 1.8, 1.5]
  - id: 2
    start: [4.5, 1.8, 1.7]
    yaw: {mode: face_drone, drone: 0}
    waypoints:
      - [4.5, -1.8, 1.7]
      - [4.5, 1.8, 1.7]
      - [4.5, -1.8, 1.7]
      - [4.5, 1.8, 1.7]
      - [4.5, -1.8, 1.7]
