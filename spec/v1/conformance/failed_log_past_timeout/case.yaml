kind: conformance_case
spec_version: 1
id: failed_log_past_timeout
title: a failed run whose log goes on past t0 + timeout
covers:
- censoring at the timeout
- 't_end = t0 + timeout: cost and map metrics there'
- snapshots after t_end ignored
description: |
  Timeout 30 s. The merged map covers half the room at 10 s, 80 cells (one wrong)
  at 25 s and the whole room at 40 s, after the timeout; the robot keeps driving to 50 s.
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
    t_s: 25.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ########??
      #.......??
      #.......??
      #.......??
      #.......??
      #.......??
      #..#....??
      #.......??
      #.......??
      ########??
  - robot: merged
    t_s: 40.0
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
  status: failed
  metrics:
    exploration_time: 30.0
    exploration_cost: 3.0
    exploration_efficiency: 26.666666666667
    map_completeness: 0.8
    map_quality: 0.79
    explorable_area: 100.0
    explored_area: 80.0
    map_error: 1.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  robot_0 moves in a straight line at 0.1 m/s from t = 0 (pose (1.5, 1.5) at t = 0, the
  next pose already 5 m away), so t0 = 0 and the path length between t0 and t is 0.1 * t m.
  The target (99 cells) is first reached at 40 s > t0 + timeout = 30 s: the run failed.
  t_end = t0 + timeout = 30 s (the log goes on to 50 s; everything after 30 s is ignored).
  exploration_time is censored at the timeout: 30 s.
  K(30) = the 25 s snapshot: columns x = 0..7, 80 cells of E, with FREE (3, 3) marked OCCUPIED.
  cost = 0.1 * 30 = 3.0 m; M = 80; efficiency = 80/3 = 26.6667; completeness = 0.8;
  map_error = 1; quality = (80 - 1)/100 = 0.79.
