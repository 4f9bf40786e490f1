kind: conformance_case
spec_version: 1
id: t0_rotation_only
title: t0 is set by a turn in place
covers:
- 't0: 0.01 rad counts as starting to move'
description: |
  The robot stands still for 3 s, turns in place (1 rad by 5 s), waits, and only
  starts to drive at 10 s. The merged map is complete at 13 s.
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
    t_s: 13.0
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
    exploration_cost: 0.3
    exploration_efficiency: 333.333333333333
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
  t0: the first pose more than 0.01 m or 0.01 rad away from the first pose is the one at 5 s
  (yaw 1 rad); the last pose before it is at 3 s: t0 = 3 s (a rule on position alone would give
  10 s). The 13 s snapshot knows all 100 cells: reached at 13 s. exploration_time = 10 s.
  Cost between 3 s and 13 s: no displacement until 10 s; 10 s -> 20 s moves 1 m, so 10 -> 13 s is
  0.3 m. efficiency = 100/0.3 = 333.333...; completeness = quality = 1.
