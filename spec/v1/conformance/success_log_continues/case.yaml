kind: conformance_case
spec_version: 1
id: success_log_continues
title: a successful run that keeps mapping after the target
covers:
- one end instant for every metric
- snapshots after t_end ignored
description: |
  The merged map reaches 99 of 100 cells (two wrong) at 20 s; at 30 s it is
  complete and correct, and the robot drives on to 50 s. Every metric is taken at 20 s.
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
  - robot: merged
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
  - robot: merged
    t_s: 20.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ##########
      #.......?#
      #........#
      #........#
      #....#...#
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
    exploration_efficiency: 49.5
    map_completeness: 0.99
    map_quality: 0.97
    explorable_area: 100.0
    explored_area: 99.0
    map_error: 2.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  robot_0 moves in a straight line at 0.1 m/s from t = 0 (pose (1.5, 1.5) at t = 0, the
  next pose already 5 m away), so t0 = 0 and the path length between t0 and t is 0.1 * t m.
  10 s: 50 cells; 20 s: all but (8, 8), 99 cells, with FREE (2, 2) and (5, 5) marked OCCUPIED.
  ceil(0.99 * 100) = 99: reached at 20 s = t_end. The 30 s snapshot is after t_end: ignored.
  exploration_time = 20; cost = 2.0; M = 99; efficiency = 99/2 = 49.5; completeness = 0.99;
  map_error = 2; quality = (99 - 2)/100 = 0.97.
