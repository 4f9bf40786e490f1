# Limited communication.
kind: setup
spec_version: 1
id: comms/maze-disc-n6-v1
title: Paper maze, 6 robots, disc communication
description: 'Beyond the paper (which assumed a 200 m range and ignored obstacles, and lists communication
  range as a parameter): the paper''s maze and robot with 6 robots whose map exchange is limited to
  a 20 m disc, obstacles ignored. Robots that split up stop sharing maps, so merged-map coverage and
  duplicated work change.'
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
    first: {x_m: -38.0, y_m: 38.0, yaw_rad: 0.0}
    step_x_m: 0.0
    step_y_m: -2.0
    max_robots: 30
  communication: {model: disc, range_m: 20.0}
environment:
  extent: {x_min_m: -40.0, y_min_m: -40.0, x_max_m: 40.0, y_max_m: 40.0}
  ground_truth: {kind: geometry, file: ../paper2015/terrains/maze.geometry.yaml}
  obstacle_height_m: 2.0
protocol:
  target_explored_fraction: 0.99
  timeout_s: 2000.0
  runs: 5
  sampling_rate_hz: 5.0
  confidence_level: 0.95
  scoring_resolution_m: 0.2
  seeds: [101, 102, 103, 104, 105]
