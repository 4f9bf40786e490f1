# The smallest v0 setup: defaults everywhere the draft allowed them.
version: 0
name: lab/minimal-v1
robot:
  max_speed: 0.5
  max_rotation_speed: 1.0
  radius: 0.3
  laser: {beams: 90, fov: 180, range: 8, rate: 5}
n_robots: 1
start: {x: 0, y: 0}
terrain:
  size: [10, 10]
  geometry: terrains/box.geometry.yaml
