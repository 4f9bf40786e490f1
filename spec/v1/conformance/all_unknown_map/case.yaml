kind: conformance_case
spec_version: 1
id: all_unknown_map
title: a map whose every cell is unknown
covers:
- an explored map with no known cell gives values, not an error
description: |
  The merged map exists (two snapshots) but every cell is unknown.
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
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
  - robot: merged
    t_s: 30.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
      ??????????
expected:
  status: failed
  metrics:
    exploration_time: 100.0
    exploration_cost: 4.0
    exploration_efficiency: 0.0
    map_completeness: 0.0
    map_quality: 0.0
    explorable_area: 100.0
    explored_area: 0.0
    map_error: 0.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  K(t) is empty at every t: M = 0, c = 0, the target is never reached: failed. t_end =
  min(t0 + 100, last instant 40) = 40 s (t0 = 0, robot_0 at 0.1 m/s). exploration_time censored:
  100 s. cost = 4.0 m; efficiency = 0/4 = 0; completeness = 0; no known cell, so no error:
  map_error = 0, quality = (0 - 0)/100 = 0.
reading: |
  An explored map with no known cell is still a map: the definitions give M = 0
  and values of 0, not an error and not null (null is for a run without any map).
