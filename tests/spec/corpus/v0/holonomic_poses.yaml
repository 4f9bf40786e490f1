# v0 with explicit start poses, a holonomic robot, a map_server ground truth, no comm range.
kind: setup
version: 0
name: lab/office-v2
robot:
  drive: holonomic
  max_speed: 0.8
  max_rotation_speed: 2.0
  radius: 0.2
  laser: {model: Hokuyo UTM-30LX, beams: 1081, fov: 270, min_range: 0.1, range: 30, rate: 40, noise: 0.01}
n_robots: 2
start:
  poses: [[1.0, 1.0, 0.0], [1.0, 2.0]]
terrain:
  size: [20, 12]
  map: maps/office.yaml
protocol: {timeout: 900, runs: 3, seeds: [1, 2, 3]}
