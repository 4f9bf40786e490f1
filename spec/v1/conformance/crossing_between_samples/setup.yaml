kind: setup
spec_version: 1
id: conformance/crossing-between-samples-v1
description: the target is reached between two sampling instants
robot_types:
  - name: bot
    locomotion: {max_linear_speed_m_s: 1.0, max_angular_speed_rad_s: 1.0, footprint_radius_m: 0.2}
    laser: {beams: 90, field_of_view_deg: 180, max_range_m: 5.0, rate_hz: 5}
fleet:
  groups: [{robot_type: bot, count: 1}]
  start: {kind: explicit, poses: [{x_m: 1.5, y_m: 1.5}]}
environment:
  extent: {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 10.0, y_max_m: 10.0}
  ground_truth: {kind: occupancy_map, yaml: gt.yaml}
protocol: {target_explored_fraction: 0.99, timeout_s: 100.0, sampling_rate_hz: 1.0, scoring_resolution_m: 1.0}
