# Four drones switching formations, hovering 5 s between switches, with
# anonymous detections (the detector cannot tell drones apart) written in
# the yaw-aligned body frame.
name: four_drone_formation
seed: 11
limits: {max_velocity: 0.8, max_acceleration: 0.8}
formation:
  count: 4                 # drones 0..3; or drones: [ids]
  spacing_m: 1.8
  altitude_m: 1.4
  stagger_m: 0.3
  hover_s: 5
  assign: auto
  yaw: face_centroid
  steps:
    - {shape: square, hover_s: 8}
    - {shape: line, heading_deg: 30}
    - {shape: v, center: [3, 0]}
    - {shape: column, center: [3, 0], heading_deg: 90, yaw: {mode: constant, heading_deg: 0}}
    - {shape: circle, center: [0, 0], spacing_m: 2.2, min_time_s: 10, hover_s: 8}
sensors:
  detection:
    anonymous: true
    output_frame: yaw_aligned
  vio:
    pos_drift_m_per_sqrt_m: 0.06
