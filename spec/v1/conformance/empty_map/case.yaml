kind: conformance_case
spec_version: 1
id: empty_map
title: a map of zero cells
covers:
- a 0 x 0 map is a map with no known cell
description: |
  The merged map's snapshots have width and height 0 (as a map topic published
  before the first scan).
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
    grid: |2+

  - robot: merged
    t_s: 30.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |2+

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
  A map of no cells knows no cell: K(t) is empty, as in all_unknown_map. M = 0, never reached:
  failed; t_end = 40 s (the log's last instant); time censored at 100 s; cost 4.0 m;
  efficiency 0; completeness 0; map_error 0; quality 0.
reading: |
  Same reading as all_unknown_map: a map without cells is a map with K empty.
