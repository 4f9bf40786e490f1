kind: conformance_case
spec_version: 1
id: map_beyond_ground_truth
title: known cells outside the ground truth are errors
covers:
- 'map error: a known cell outside G''s extent'
description: |
  The merged map is 12 x 12 cells at 1 m with origin (-1, -1): the room exactly,
  plus a one-cell band of FREE cells all around it, outside the terrain.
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
    origin: [-1.0, -1.0, 0.0]
    grid: |
      ............
      .##########.
      .#........#.
      .#........#.
      .#........#.
      .#........#.
      .#........#.
      .#........#.
      .#........#.
      .#........#.
      .##########.
      ............
expected:
  status: success
  metrics:
    exploration_time: 10.0
    exploration_cost: 1.0
    exploration_efficiency: 100.0
    map_completeness: 1.0
    map_quality: 0.56
    explorable_area: 100.0
    explored_area: 100.0
    map_error: 44.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  Inside G's extent the map equals G: 100 known cells of E, none wrong. Beyond the extent it
  knows 12 * 12 - 10 * 10 = 44 cells (on G's lattice extended outwards, same 1 m cells): each is
  an error. Reached at 10 s (100 >= 99). robot_0 moves in a straight line at 0.1 m/s from t = 0 (pose (1.5, 1.5) at t = 0, the
  next pose already 5 m away), so t0 = 0 and the path length between t0 and t is 0.1 * t m.
  exploration_time = 10; cost = 1.0; efficiency = 100; completeness = 1; map_error = 44;
  quality = (100 - 44)/100 = 0.56.
