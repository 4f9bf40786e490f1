kind: conformance_case
spec_version: 1
id: censored_log_ends_early
title: target never reached, log ends before the timeout
covers:
- censoring
- t_end = the log's last instant when earlier than t0 + timeout
- time_to_50
description: |
  Timeout 100 s, but the log ends at 40 s with 70 % of the room known.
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
    t_s: 20.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ######????
      #.....????
      #.....????
      #.....????
      #.....????
      #.....????
      #.....????
      #.....????
      #.....????
      ######????
  - robot: merged
    t_s: 40.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      #######???
      #......???
      #......???
      #......???
      #......???
      #......???
      #..#...???
      #......???
      #......???
      #######???
expected:
  status: failed
  metrics:
    exploration_time: 100.0
    exploration_cost: 4.0
    exploration_efficiency: 17.5
    map_completeness: 0.7
    map_quality: 0.69
    explorable_area: 100.0
    explored_area: 70.0
    map_error: 1.0
    time_to_50: 20.0
    time_to_90: 100.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  robot_0 drives at 0.1 m/s from t = 0 to its last pose at 40 s: t0 = 0.
  20 s: 60 cells; 40 s: 70 cells (x <= 6), FREE (3, 3) marked OCCUPIED. 99 cells never reached:
  failed; t_end = min(t0 + 100, last instant 40) = 40 s. exploration_time censored at the
  timeout: 100 s. cost = 4.0 m; M = 70; efficiency = 70/4 = 17.5; completeness = 0.7;
  map_error = 1; quality = (70 - 1)/100 = 0.69.
  time_to_50: c = 0 before 20 s, 0.6 at 20 s: 20 s. time_to_90: never, censored: 100 s.
