# Heterogeneous fleet.
kind: setup
spec_version: 1
id: hetero/cross-2scout-2mapper-v1
title: 'Heterogeneous fleet on the paper''s cross: 2 scouts, 2 mapper(s)'
description: 'Beyond the paper (which used a homogeneous fleet and names homogeneity as a parameter):
  2 fast scouts (2 m/s, 8 m laser over 270 degrees) and 2 slow mapper(s) (0.5 m/s, 40 m laser over
  360 degrees) on the paper''s cross terrain, starting on the paper''s line (scouts first). Whether
  an explorer sends the right robot to the right frontier shows here.'
robot_types:
- name: scout
  model_name: small fast robot, short-range laser
  locomotion: {model: differential_drive, max_linear_speed_m_s: 2.0, max_angular_speed_rad_s: 4.0,
    footprint_radius_m: 0.2}
  computing: {cpus: 1, ram_gb: 1.0}
  laser: {model_name: short-range 2D lidar, beams: 270, field_of_view_deg: 270.0, max_range_m: 8.0,
    rate_hz: 10.0, range_noise_std_m: 0.03}
  odometry_noise: {position_std_m: 0.03, rotation_std_rad: 0.03}
- name: mapper
  model_name: slow robot, long-range laser
  locomotion: {model: differential_drive, max_linear_speed_m_s: 0.5, max_angular_speed_rad_s: 1.5,
    footprint_radius_m: 0.35}
  computing: {cpus: 4, ram_gb: 8.0}
  laser: {model_name: long-range 2D lidar, beams: 360, field_of_view_deg: 360.0, max_range_m: 40.0,
    rate_hz: 10.0, range_noise_std_m: 0.01}
  odometry_noise: {position_std_m: 0.01, rotation_std_rad: 0.01}
fleet:
  groups:
  - {robot_type: scout, count: 2}
  - {robot_type: mapper, count: 2}
  start:
    kind: line
    first: {x_m: -38.0, y_m: 38.0, yaw_rad: 0.0}
    step_x_m: 0.0
    step_y_m: -2.0
    max_robots: 30
  communication: {model: disc, range_m: 200.0}
environment:
  extent: {x_min_m: -40.0, y_min_m: -40.0, x_max_m: 40.0, y_max_m: 40.0}
  ground_truth: {kind: geometry, file: ../paper2015/terrains/cross.geometry.yaml}
  obstacle_height_m: 2.0
protocol:
  target_explored_fraction: 0.99
  timeout_s: 2000.0
  runs: 5
  sampling_rate_hz: 5.0
  confidence_level: 0.95
  scoring_resolution_m: 0.2
  seeds: [101, 102, 103, 104, 105]
