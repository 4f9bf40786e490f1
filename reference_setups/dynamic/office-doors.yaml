# Scheduled doors.
kind: setup
spec_version: 1
id: dynamic/office-doors-n4-v1
title: Office floor whose doors open and close on a schedule
description: 'Beyond the paper (dynamicity is one of its terrain parameters): an office floor (generate_office,
  seed 3) whose eight doors are closed at the start and open one by one every 60 s from t = 30 s;
  every third door closes again from t = 900 s. Explorers must revisit frontiers that appear behind
  newly opened doors. 4 robots start in the corridor.'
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
  - {robot_type: pioneer3dx, count: 4}
  start:
    kind: line
    first: {x_m: 1.0, y_m: 7.5, yaw_rad: 0.0}
    step_x_m: 1.0
    step_y_m: 0.0
    max_robots: 8
  communication: {model: disc, range_m: 200.0}
environment:
  extent: {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 25.6, y_max_m: 15.0}
  ground_truth: {kind: geometry, file: terrains/office-doors-s3.geometry.yaml}
  obstacle_height_m: 2.0
  events:
  - {kind: door, t_s: 30.0, door: door_s0, action: open}
  - {kind: door, t_s: 90.0, door: door_s1, action: open}
  - {kind: door, t_s: 150.0, door: door_s2, action: open}
  - {kind: door, t_s: 210.0, door: door_s3, action: open}
  - {kind: door, t_s: 270.0, door: door_n0, action: open}
  - {kind: door, t_s: 330.0, door: door_n1, action: open}
  - {kind: door, t_s: 390.0, door: door_n2, action: open}
  - {kind: door, t_s: 450.0, door: door_n3, action: open}
  - {kind: door, t_s: 900.0, door: door_s0, action: close}
  - {kind: door, t_s: 1020.0, door: door_s3, action: close}
  - {kind: door, t_s: 1140.0, door: door_n2, action: close}
protocol:
  target_explored_fraction: 0.99
  timeout_s: 2000.0
  runs: 5
  sampling_rate_hz: 5.0
  confidence_level: 0.95
  scoring_resolution_m: 0.2
  seeds: [101, 102, 103, 104, 105]
