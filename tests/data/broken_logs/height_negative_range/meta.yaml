format_version: 1
drones: [0, 1]
detection_frame: yaw_aligned_body
antennas:
  1: [[0, 0, 0.1], [0.1, 0, 0]]
provenance:
  kind: simulated
  scenario: broken_logs
  seed: 1
  software_version: 0.1.0
