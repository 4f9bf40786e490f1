# Large terrain.
kind: setup
spec_version: 1
id: large/maze-200m-n10-v1
title: Large maze, 200 m x 200 m, 10 robots
description: 'Beyond the paper: terrain size is one of the paper''s parameters. A 25 x 25 maze of
  8 m cells (the paper''s lattice) spanning 200 m x 200 m, 5 % of its walls removed (generate_maze,
  seed 7); with a 30 m laser the frontier is always local, so the fleet must spread. 10 robots start
  on a grid in the top-left cell; timeout 7200 s.'
robot_types:
- name: pioneer3dx
  model_name: Pioneer 3-DX
  locomotion: {model: differential_drive, max_linear_speed_m_s: 1.2, max_angular_speed_rad_s: 5.24,
    footprint_radius_m: 0.26}
  computing: {cpus: 2, ram_gb: 2.0}
  laser: {model_name: SICK LMS500, beams: 180, field_of_view_deg: 180.0, max_range_m: 30.0, rate_hz: 10.0,
    range_noise_std_m: 0.01}
  odometry_noise: {position_std_m: 0.022, rotation_std_rad: 0.02}
fleet:
  groups:
  - {robot_type: pioneer3dx, count: 10}
  start:
    kind: explicit
    poses:
    - {x_m: 1.5, y_m: 198.5, yaw_rad: 0.0}
    - {x_m: 3.0, y_m: 198.5, yaw_rad: 0.0}
    - {x_m: 4.5, y_m: 198.5, yaw_rad: 0.0}
    - {x_m: 6.0, y_m: 198.5, yaw_rad: 0.0}
    - {x_m: 1.5, y_m: 197.0, yaw_rad: 0.0}
    - {x_m: 3.0, y_m: 197.0, yaw_rad: 0.0}
    - {x_m: 4.5, y_m: 197.0, yaw_rad: 0.0}
    - {x_m: 6.0, y_m: 197.0, yaw_rad: 0.0}
    - {x_m: 1.5, y_m: 195.5, yaw_rad: 0.0}
    - {x_m: 3.0, y_m: 195.5, yaw_rad: 0.0}
  communication: {model: disc, range_m: 200.0}
environment:
  extent: {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 200.0, y_max_m: 200.0}
  ground_truth: {kind: geometry, file: terrains/maze-25x25-s7.geometry.yaml}
  obstacle_height_m: 2.0
protocol:
  target_explored_fraction: 0.99
  timeout_s: 7200.0
  runs: 5
  sampling_rate_hz: 5.0
  confidence_level: 0.95
  scoring_resolution_m: 0.2
  seeds: [101, 102, 103, 104, 105]
