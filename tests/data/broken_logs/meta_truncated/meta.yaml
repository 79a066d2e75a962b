format_version: 1
drones: [0, 1]
