# A ~25 s two-drone flight for quick experiment tests (tests/notebook_test.sh,
# apps/experiment_test.cc). Drone 1 loops around drone 0 with stops, so there
# is motion for the initialization and hover for the pruning to act on.
name: short_two_drone
seed: 7
limits: {max_velocity: 1.5, max_acceleration: 2.0}
final_hover_s: 2.0
drones:
  - id: 0
    start: [0.0, 0.0, 1.3]
    start_hover_s: 2.0
    yaw: {mode: face_drone, drone: 1}
    limits: {max_velocity: 0.4, max_acceleration: 0.5}
    waypoints:
      - {p: [0.4, 0.3, 1.5], hover_s: 6.0}
      - {p: [0.0, 0.0, 1.3], hover_s: 4.0}
  - id: 1
    start: [3.0, 0.0, 1.5]
    start_hover_s: 2.0
    yaw: {mode: face_drone, drone: 0}
    waypoints:
      - [1.5, 2.5, 1.2]
      - {p: [-2.5, 0.5, 1.6], hover_s: 3.0}
      - [-1.5, -2.5, 1.2]
      - {p: [2.7, 0.0, 1.5], hover_s: 3.0}
      - [1.0, 2.3, 1.4]
      - {p: [-2.3, 1.2, 1.2], hover_s: 3.0}
