# The built-in five-drone formation flight with harsher UWB and a second
# antenna per drone: only the sensors change, the flight comes from `base`.
base: five_drone_formation
name: five_drone_noisy_uwb
sensors:
  uwb:
    noise_std_m: 0.15
    outlier_rate: 0.08
    antennas: [[0.1, 0, 0.08], [-0.1, 0, 0.08]]
