kind: conformance_case
spec_version: 1
id: robot_never_moves
title: 'no robot moves: t0 is the first pose, the cost is zero'
covers:
- t0 without motion
- efficiency undefined for zero cost
description: |
  The robot never moves, yet the merged map is complete at 10 s.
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
    exploration_cost: 0.0
    exploration_efficiency: null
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
  No pose leaves the first one: t0 = the earliest first pose, 0 s. Reached at 10 s:
  exploration_time = 10. Cost 0 m; efficiency = 100/0 is undefined: null with a reason.
  completeness = quality = 1.
