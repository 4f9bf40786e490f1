kind: conformance_case
spec_version: 1
id: merged_and_robot_maps
title: robot maps time the run, the merged map is the end map
covers:
- with per-robot maps the merged map is not used for c(t)
- 'end map: the merged map''s snapshot at or before t_end'
description: |
  One robot with its own map and a merged map. The merged map already covers the
  room at 5 s (with three wrong cells) but c(t) comes from the robot's map, which reaches the
  target at 20 s. A corrected merged map arrives at 30 s, after the end.
inputs:
  setup: setup.yaml
  ground_truth_picture: |
    ##########
    #........#
    #........#
    #........#
    #........#
    #........#
    #........#
    #........#
    #........#
    ##########
  trajectories:
  - robot: robot_0
    source: ground_truth
    file: robot_0.tum
  maps:
  - robot: robot_0
    t_s: 10.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      #####?????
      #....?????
      #....?????
      #....?????
      #....?????
      #....?????
      #....?????
      #....?????
      #....?????
      #####?????
  - robot: robot_0
    t_s: 20.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ##########
      #.......?#
      #........#
      #........#
      #........#
      #........#
      #........#
      #........#
      #........#
      ##########
  - robot: merged
    t_s: 5.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ##########
      #........#
      #........#
      #.....#..#
      #..#.....#
      #........#
      #........#
      #.#......#
      #........#
      ##########
  - robot: merged
    t_s: 30.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ##########
      #........#
      #........#
      #........#
      #........#
      #........#
      #........#
      #........#
      #........#
      ##########
expected:
  status: success
  metrics:
    exploration_time: 20.0
    exploration_cost: 2.0
    exploration_efficiency: 50.0
    map_completeness: 1.0
    map_quality: 0.97
    explorable_area: 100.0
    explored_area: 100.0
    map_error: 3.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  robot_0 moves in a straight line at 0.1 m/s from t = 0 (pose (1.5, 1.5) at t = 0, the
  next pose already 5 m away), so t0 = 0 and the path length between t0 and t is 0.1 * t m.
  c(t) from robot_0's map: 50 cells at 10 s, 99 at 20 s (all but (8, 8)): reached at 20 s
  (the merged map's 100 cells at 5 s do not count for c(t)). exploration_time = 20, cost = 2.0.
  End map: the merged map's last snapshot at or before t_end = 20 s, the 5 s one: 100 known cells
  of E, FREE (2, 2), (3, 5), (6, 6) marked OCCUPIED. M = 100; efficiency = 100/2 = 50;
  completeness = 1; map_error = 3; quality = (100 - 3)/100 = 0.97.
reading: |
  The end map is read as the merged map whenever there is one (the v1 rule), taken
  at t_end like every other metric.
