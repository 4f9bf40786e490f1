# A small setup of one's own: two robots exploring two rooms.
kind: setup
spec_version: 1
id: my-lab/two-rooms-n2-v1
title: Two rooms, two robots
description: Two 8 m rooms joined by a 2 m gap; a quick check of an exploration stack.
robot_types:
  - name: turtlebot
    model_name: TurtleBot 3 Burger
    locomotion: {model: differential_drive, max_linear_speed_m_s: 0.22,
                 max_angular_speed_rad_s: 2.84, footprint_radius_m: 0.105}
    laser: {model_name: LDS-01, beams: 360, field_of_view_deg: 360, max_range_m: 3.5,
            rate_hz: 5, range_noise_std_m: 0.01}
    odometry_noise: {position_std_m: 0.01, rotation_std_rad: 0.01}
fleet:
  groups: [{robot_type: turtlebot, count: 2}]
  start:
    kind: explicit
    poses: [{x_m: 1.0, y_m: 1.0}, {x_m: 1.0, y_m: 2.0}]
  communication: {model: disc, range_m: 10.0}
environment:
  extent: {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 16.0, y_max_m: 8.0}
  ground_truth: {kind: geometry, file: two-rooms.geometry.yaml}
  obstacle_height_m: 0.5
protocol:
  target_explored_fraction: 0.95
  timeout_s: 600
  runs: 3
  scoring_resolution_m: 0.1
  seeds: [1, 2, 3]
