# Moving obstacles.
kind: setup
spec_version: 1
id: dynamic/loop-moving-n4-v1
title: Paper loop with two obstacles moving around the ring
description: 'Beyond the paper: the paper''s loop with two round obstacles (0.4 m radius, 0.6 m/s)
  circling the ring corridor in opposite directions, a stand-in for people walking. They are not part
  of the static ground truth; they disturb laser scans, planning and the map.'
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
    first: {x_m: -38.0, y_m: 38.0, yaw_rad: 0.0}
    step_x_m: 0.0
    step_y_m: -2.0
    max_robots: 30
  communication: {model: disc, range_m: 200.0}
environment:
  extent: {x_min_m: -40.0, y_min_m: -40.0, x_max_m: 40.0, y_max_m: 40.0}
  ground_truth: {kind: geometry, file: ../paper2015/terrains/loop.geometry.yaml}
  obstacle_height_m: 2.0
  events:
  - kind: moving_obstacle
    name: walker_cw
    radius_m: 0.4
    speed_m_s: 0.6
    waypoints:
    - [35.5, 35.5]
    - [35.5, -35.5]
    - [-35.5, -35.5]
    - [-35.5, 35.5]
    start_s: 0.0
  - kind: moving_obstacle
    name: walker_ccw
    radius_m: 0.4
    speed_m_s: 0.6
    waypoints:
    - [35.5, -35.5]
    - [35.5, 35.5]
    - [-35.5, 35.5]
    - [-35.5, -35.5]
    start_s: 0.0
protocol:
  target_explored_fraction: 0.99
  timeout_s: 2000.0
  runs: 5
  sampling_rate_hz: 5.0
  confidence_level: 0.95
  scoring_resolution_m: 0.2
  seeds: [101, 102, 103, 104, 105]
