# Open fields: 3 obstacle densities x 4 fleet sizes. Geometry: mrscore.setups.generators.
kind: sweep
spec_version: 1
id: fields/sweep-v1
id_template: fields/{density}-n{n}-v1
title: Open fields at three obstacle densities
title_template: "field {density}, fleet of {n}"
description: 'Beyond the paper: 60 m x 60 m open fields with scattered boxes and pillars (1-4 m) covering
  5 %, 12 % and 20 % of the area (mrscore.setups.generators.generate_field, seeds 5, 12, 20), at least
  1.2 m (1.0 m at 20 %) apart so the free space stays connected. Open terrain favours many robots;
  the density axis shows how clutter breaks laser coverage. A 4.5 m strip along the west wall is kept
  clear for the start line: robot i at (2, 58 - 2 i).'
base:
  description: One open field with the paper's robot and protocol; see fields/sweep-v1 for the densities
    and rationale.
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
    - {robot_type: pioneer3dx, count: 1}
    start:
      kind: line
      first: {x_m: 2.0, y_m: 58.0, yaw_rad: 0.0}
      step_x_m: 0.0
      step_y_m: -2.0
      max_robots: 28
    communication: {model: disc, range_m: 200.0}
  environment:
    extent: {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 60.0, y_max_m: 60.0}
    ground_truth: {kind: geometry, file: terrains/field-d05.geometry.yaml}
    obstacle_height_m: 2.0
  protocol:
    target_explored_fraction: 0.99
    timeout_s: 2000.0
    runs: 5
    sampling_rate_hz: 5.0
    confidence_level: 0.95
    scoring_resolution_m: 0.2
    seeds: [101, 102, 103, 104, 105]
axes:
- name: density
  values:
    d05:
      environment:
        ground_truth: {kind: geometry, file: terrains/field-d05.geometry.yaml}
    d12:
      environment:
        ground_truth: {kind: geometry, file: terrains/field-d12.geometry.yaml}
    d20:
      environment:
        ground_truth: {kind: geometry, file: terrains/field-d20.geometry.yaml}
- name: n
  path: fleet.groups.0.count
  values: [1, 4, 8, 16]
algorithms:
  explorers: [nearest_frontier]
  mergers: [greedy, probabilistic]
