kind: setup
spec_version: 1
id: lab/office-v2
robot_types:
  - name: robot
    locomotion: {model: holonomic, max_linear_speed_m_s: 0.8, max_angular_speed_rad_s: 2.0, footprint_radius_m: 0.2}
    laser: {model_name: Hokuyo UTM-30LX, beams: 1081, field_of_view_deg: 270, min_range_m: 0.1, max_range_m: 30, rate_hz: 40, range_noise_std_m: 0.01}
fleet:
  groups: [{robot_type: robot, count: 2}]
  start:
    kind: explicit
    poses: [{x_m: 1.0, y_m: 1.0, yaw_rad: 0.0}, {x_m: 1.0, y_m: 2.0}]
  communication: {model: unlimited}
environment:
  extent: {x_min_m: -10, y_min_m: -6, x_max_m: 10, y_max_m: 6}
  ground_truth: {kind: occupancy_map, yaml: maps/office.yaml}
protocol: {timeout_s: 900, runs: 3, seeds: [1, 2, 3]}
