kind: conformance_case
spec_version: 1
id: target_before_t0
title: the map is complete before any robot moves
covers:
- a crossing before t0 counts as 0
description: |
  The merged map is complete at 2 s (a map known in advance); the robot starts
  to move only after 5 s.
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
    t_s: 2.0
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
    exploration_time: 0.0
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
  t0: the first pose away from (1.5, 1.5) is at 15 s, the last before it at 5 s: t0 = 5 s. The
  target is reached at 2 s, before t0: exploration_time = 0, and the end is t0 itself, so no
  path is counted: cost = 0 m, efficiency = 100/0 undefined (null). K at the end is the 2 s
  snapshot: completeness = quality = 1.
reading: |
  A crossing before t0 is read as in v1: it counts as 0 and the run ends at t0
  (t_end = max(crossing, t0)); either reading of t_end gives zero cost here.
