kind: conformance_case
spec_version: 1
id: ground_truth_poses_preferred
title: ground-truth poses are used for the cost
covers:
- 'pose source: ground truth preferred over estimates'
description: |
  robot_0 has ground-truth poses (a straight line) and its own estimates (a
  zig-zag). The cost is the ground-truth path.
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
    file: robot_0.gt.tum
  - robot: robot_0
    source: estimate
    file: robot_0.est.tum
  maps:
  - robot: merged
    t_s: 10.0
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
    exploration_cost: 1.0
    exploration_efficiency: 100.0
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
  Ground truth: 0.1 m/s from t = 0: t0 = 0, path 0..10 s = 1.0 m. (The estimates would give
  2 * sqrt(0.5^2 + 1^2) = 2.236 m.) Complete at 10 s: exploration_time 10; efficiency 100;
  completeness = quality = 1.
