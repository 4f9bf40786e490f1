kind: conformance_case
spec_version: 1
id: trajectories_without_map
title: trajectories and no map at all
covers:
- cost and per-robot distance from trajectories alone
- map metrics null with a reason
description: |
  Two robots' trajectories, no map. The cost is defined; every metric that needs
  a map is null.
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
  - robot: robot_1
    source: ground_truth
    file: robot_1.tum
  maps: []
expected:
  status: unknown
  metrics:
    exploration_time: null
    exploration_cost: 6.0
    exploration_efficiency: null
    map_completeness: null
    map_quality: null
    explorable_area: 100.0
    explored_area: null
    robot_distance/robot_0: 4.0
    robot_distance/robot_1: 2.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  t0 = 0 (robot_0 drives from its first pose). No map: c(t) is undefined, the target cannot be
  reached, t_end = min(t0 + 100, last instant 45) = 45 s. robot_0: 0.1 m/s over 0..40 s = 4.0 m
  (its log ends at 40 s); robot_1: (8.5, 8.5) -> (8.5, 6.5) over 5..45 s = 2.0 m. cost = 6.0 m.
  exploration_time, efficiency, completeness, quality and explored_area need a map: null, each
  with a reason. P depends on G and S only: 100 m2.
reading: |
  exploration_time is read as a map metric (null), not as censored at the
  timeout; the status is "unknown": without a map nothing tells whether the target
  was reached.
