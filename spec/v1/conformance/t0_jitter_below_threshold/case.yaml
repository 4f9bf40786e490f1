kind: conformance_case
spec_version: 1
id: t0_jitter_below_threshold
title: pose jitter below 0.01 m / 0.01 rad is not motion
covers:
- t0 thresholds measured from the first pose
- cost starts at t0
description: |
  The robot's first poses wobble by 5 mm and 0.005 rad; it drives off at 8 s.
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
    t_s: 16.0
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
    exploration_time: 10.0
    exploration_cost: 1.8
    exploration_efficiency: 55.555555555556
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
  Distances from the first pose (1.5, 1.5, 0): 2 s: 0.005 m; 4 s: 0.005 m; 6 s: 0 m and
  0.005 rad; all within 0.01 m / 0.01 rad. 8 s: 1 m away: the first moved pose; t0 = 6 s.
  Complete map at 16 s: exploration_time = 10 s. Cost from 6 s to 16 s: 6 -> 8 s: 1.0 m;
  8 -> 18 s moves 1 m, so 8 -> 16 s: 0.8 m; total 1.8 m (the jitter before t0 is not counted).
  efficiency = 100/1.8 = 55.5556; completeness = quality = 1.
