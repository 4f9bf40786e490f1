# Generated mazes: 4 terrains x 4 fleet sizes. Geometry: mrscore.setups.generators.
kind: sweep
spec_version: 1
id: mazes/sweep-v1
id_template: mazes/{terrain}-n{n}-v1
title: Generated perfect mazes of several sizes and seeds
title_template: "maze {terrain}, fleet of {n}"
description: 'Beyond the paper: mazes carved by a randomised depth-first search (mrscore.setups.generators.generate_maze,
  fixed seeds 1-4): 8 x 8 cells of 5 m (two seeds), 12 x 12 cells of 4 m with 10 % of the walls removed
  (loops), 16 x 10 cells of 3 m (narrow corridors, 2.85 m between faces). The three perfect mazes
  have exactly one path between two cells, so many dead ends: the hardest case for a frontier explorer''s
  backtracking; the braided one adds loops. Robots start on a 3 x 3 grid (0.7 m pitch) in the top-left
  cell; the paper''s Pioneer 3-DX and protocol.'
base:
  description: One generated maze with the paper's robot and protocol; see mazes/sweep-v1 for the
    generator settings and rationale.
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
    start: &id003
      kind: explicit
      poses:
      - {x_m: 1.0, y_m: 39.0, yaw_rad: 0.0}
      - {x_m: 1.7, y_m: 39.0, yaw_rad: 0.0}
      - {x_m: 2.4, y_m: 39.0, yaw_rad: 0.0}
      - {x_m: 1.0, y_m: 38.3, yaw_rad: 0.0}
      - {x_m: 1.7, y_m: 38.3, yaw_rad: 0.0}
      - {x_m: 2.4, y_m: 38.3, yaw_rad: 0.0}
      - {x_m: 1.0, y_m: 37.6, yaw_rad: 0.0}
      - {x_m: 1.7, y_m: 37.6, yaw_rad: 0.0}
      - {x_m: 2.4, y_m: 37.6, yaw_rad: 0.0}
    communication: {model: disc, range_m: 200.0}
  environment:
    extent: &id001 {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 40.0, y_max_m: 40.0}
    ground_truth: &id002 {kind: geometry, file: terrains/maze-8x8-s1.geometry.yaml}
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
- name: terrain
  values:
    maze-8x8-s1:
      environment:
        extent: *id001
        ground_truth: *id002
      fleet:
        start: *id003
    maze-8x8-s2:
      environment:
        extent: {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 40.0, y_max_m: 40.0}
        ground_truth: {kind: geometry, file: terrains/maze-8x8-s2.geometry.yaml}
      fleet:
        start:
          kind: explicit
          poses:
          - {x_m: 1.0, y_m: 39.0, yaw_rad: 0.0}
          - {x_m: 1.7, y_m: 39.0, yaw_rad: 0.0}
          - {x_m: 2.4, y_m: 39.0, yaw_rad: 0.0}
          - {x_m: 1.0, y_m: 38.3, yaw_rad: 0.0}
          - {x_m: 1.7, y_m: 38.3, yaw_rad: 0.0}
          - {x_m: 2.4, y_m: 38.3, yaw_rad: 0.0}
          - {x_m: 1.0, y_m: 37.6, yaw_rad: 0.0}
          - {x_m: 1.7, y_m: 37.6, yaw_rad: 0.0}
          - {x_m: 2.4, y_m: 37.6, yaw_rad: 0.0}
    maze-12x12-s3:
      environment:
        extent: {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 48.0, y_max_m: 48.0}
        ground_truth: {kind: geometry, file: terrains/maze-12x12-s3.geometry.yaml}
      fleet:
        start:
          kind: explicit
          poses:
          - {x_m: 1.0, y_m: 47.0, yaw_rad: 0.0}
          - {x_m: 1.7, y_m: 47.0, yaw_rad: 0.0}
          - {x_m: 2.4, y_m: 47.0, yaw_rad: 0.0}
          - {x_m: 1.0, y_m: 46.3, yaw_rad: 0.0}
          - {x_m: 1.7, y_m: 46.3, yaw_rad: 0.0}
          - {x_m: 2.4, y_m: 46.3, yaw_rad: 0.0}
          - {x_m: 1.0, y_m: 45.6, yaw_rad: 0.0}
          - {x_m: 1.7, y_m: 45.6, yaw_rad: 0.0}
          - {x_m: 2.4, y_m: 45.6, yaw_rad: 0.0}
    maze-16x10-s4:
      environment:
        extent: {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 48.0, y_max_m: 30.0}
        ground_truth: {kind: geometry, file: terrains/maze-16x10-s4.geometry.yaml}
      fleet:
        start:
          kind: explicit
          poses:
          - {x_m: 1.0, y_m: 29.0, yaw_rad: 0.0}
          - {x_m: 1.7, y_m: 29.0, yaw_rad: 0.0}
          - {x_m: 2.4, y_m: 29.0, yaw_rad: 0.0}
          - {x_m: 1.0, y_m: 28.3, yaw_rad: 0.0}
          - {x_m: 1.7, y_m: 28.3, yaw_rad: 0.0}
          - {x_m: 2.4, y_m: 28.3, yaw_rad: 0.0}
          - {x_m: 1.0, y_m: 27.6, yaw_rad: 0.0}
          - {x_m: 1.7, y_m: 27.6, yaw_rad: 0.0}
          - {x_m: 2.4, y_m: 27.6, yaw_rad: 0.0}
- name: n
  path: fleet.groups.0.count
  values: [1, 2, 4, 8]
algorithms:
  explorers: [nearest_frontier]
  mergers: [greedy, probabilistic]
