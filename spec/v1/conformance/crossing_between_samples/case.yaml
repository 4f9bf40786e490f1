kind: conformance_case
spec_version: 1
id: crossing_between_samples
title: the target is reached between two sampling instants
covers:
- c(t) evaluated at every snapshot time, not only on the sampling grid
- times exact at the log's precision
description: |
  Sampling rate 1 Hz, but the merged map that reaches the target is stamped
  12.3 s. The exploration time is 12.3 s, not 12 or 13.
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
    t_s: 6.7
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
    t_s: 12.3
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
  tolerance: 1.0e-09
  status: success
  metrics:
    exploration_time: 12.3
    exploration_cost: 1.23
    exploration_efficiency: 81.30081300813
    map_completeness: 1.0
    map_quality: 1.0
    explorable_area: 100.0
    explored_area: 100.0
    map_error: 0.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  robot_0 moves in a straight line at 0.1 m/s from t = 0 (pose (1.5, 1.5) at t = 0, the
  next pose already 5 m away), so t0 = 0 and the path length between t0 and t is 0.1 * t m.
  c(t) is evaluated at t0, every 1 s after it, at every snapshot time and at t_end: 0 until
  6.7 s, 0.5 from 6.7 s, 1.0 from 12.3 s. Reached at 12.3 s exactly: exploration_time = 12.3 s;
  cost = 0.1 * 12.3 = 1.23 m; efficiency = 100 / 1.23 = 81.30081...; completeness =
  quality = 1.
