kind: setup
spec_version: 1
id: test/room-n2-v1
title: Two robots in a room
robot_types:
  - name: p3dx
    model_name: Pioneer 3-DX
    locomotion: {model: differential_drive, max_linear_speed_m_s: 1.2, max_angular_speed_rad_s: 5.24, footprint_radius_m: 0.25}
    computing: {cpus: 2, ram_gb: 2}
    laser: {model_name: SICK LMS500, beams: 180, field_of_view_deg: 180, max_range_m: 30, rate_hz: 10}
    odometry_noise: {position_std_m: 0.022, rotation_std_rad: 0.02}
fleet:
  groups: [{robot_type: p3dx, count: 2}]
  start: {kind: line, first: {x_m: -4, y_m: 4}, step_y_m: -2}
  communication: {model: disc, range_m: 200}
environment:
  extent: {x_min_m: -5, y_min_m: -5, x_max_m: 5, y_max_m: 5}
  ground_truth: {kind: geometry, file: terrains/room.geometry.yaml}
protocol: {target_explored_fraction: 0.99, timeout_s: 600, runs: 2, scoring_resolution_m: 0.1}
