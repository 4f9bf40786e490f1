# Office floor with open doors.
kind: setup
spec_version: 1
id: office/office-10-s2-n6-v1
title: Office floor, 20 rooms, 6 robots
description: 'Beyond the paper: a longer office floor (generate_office, seed 2): a 2 m corridor with
  ten 4 m x 5 m rooms on each side behind open 1 m doors. A long corridor with many small rooms rewards
  spreading robots along it; 6 robots start at its west end.'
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
  - {robot_type: pioneer3dx, count: 6}
  start:
    kind: line
    first: {x_m: 1.0, y_m: 6.3, yaw_rad: 0.0}
    step_x_m: 1.0
    step_y_m: 0.0
    max_robots: 8
  communication: {model: disc, range_m: 200.0}
environment:
  extent: {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 40.6, y_max_m: 12.6}
  ground_truth: {kind: geometry, file: terrains/office-10-s2.geometry.yaml}
  obstacle_height_m: 2.0
protocol:
  target_explored_fraction: 0.99
  timeout_s: 2000.0
  runs: 5
  sampling_rate_hz: 5.0
  confidence_level: 0.95
  scoring_resolution_m: 0.2
  seeds: [101, 102, 103, 104, 105]
