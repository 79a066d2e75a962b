# Four drones in waypoint mode: two patrol a rectangle, one climbs, one
# hovers and watches. Run with
#   swarmfuse simulate --scenario sim/scenarios/four_drone_patrol.yaml --out /tmp/patrol
name: four_drone_patrol
seed: 7
limits: {max_velocity: 1.2, max_acceleration: 1.5}
final_hover_s: 4
drones:
  - id: 0
    start: [0, 0, 1.5]
    yaw: face_centroid
    waypoints:
      - [2, 1, 1.5]                        # pass through
      - {p: [4, 0, 1.8], hover_s: 3}       # stop and hover 3 s
      - [2, -1, 1.5]
      - {p: [0, 0, 1.5], hover_s: 3}
  - id: 1
    start: [4, 3, 1.2]
    yaw: {mode: face_drone, drone: 0}
    waypoints:
      - {p: [0, 3, 1.2], hover_s: 2}
      - {p: [0, -3, 1.4], hover_s: 2, min_time_s: 8}   # take at least 8 s
      - {p: [4, -3, 1.2], hover_s: 2}
  - id: 2
    start: [-2, -1, 1.0]
    limits: {max_velocity: 0.6, max_acceleration: 0.8}
    yaw: {mode: face_point, point: [2, 0]}
    waypoints:
      - {p: [-2, -1, 2.2], hover_s: 4}
      - [-2.5, 0.5, 1.6]
      - {p: [-2, 1.5, 1.2], hover_s: 4}
  - id: 3
    start: [6, 0, 1.6]
    yaw: {mode: constant, heading_deg: 180}
sensors:
  uwb:
    noise_std_m: 0.08
    outlier_rate: 0.03
  detection:
    rate_hz: 25
    miss_rate: 0.05
