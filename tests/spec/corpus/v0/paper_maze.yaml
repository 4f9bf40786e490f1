# The draft (v0) format: one robot type, flat unit-less fields.
version: 0
name: paper2015/maze-n3-v1
title: Maze, three robots
robot:
  model: Pioneer 3-DX
  max_speed: 1.2
  max_rotation_speed: 5.24
  radius: 0.25
  cpus: 2
  ram_gb: 2
  laser: {model: SICK LMS500, beams: 180, fov: 180, range: 30, rate: 10}
  odometry_noise: [0.022, 0.02]
n_robots: 3
start: {x: -38, y: 38, spacing: 2}
comm_range: 200
terrain:
  extent: [-40, -40, 40, 40]
  geometry: terrains/maze.geometry.yaml
  wall_height: 2
protocol: {target: 0.99, timeout: 2000, runs: 5, rate: 5, resolution: 0.2}
