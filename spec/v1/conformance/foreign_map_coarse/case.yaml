kind: conformance_case
spec_version: 1
id: foreign_map_coarse
title: a 2 m map scored on a 1 m ground truth
covers:
- nearest-cell resampling from a coarser map
- map errors
description: |
  The merged map has 2 m cells: its 16 border cells OCCUPIED, its 3 x 3 inside
  FREE. On the 1 m ground truth each 2 m cell paints 2 x 2 cells, so the 1 m ring of free cells
  just inside the walls comes out OCCUPIED.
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
    resolution_m: 2.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      #####
      #...#
      #...#
      #...#
      #####
expected:
  status: success
  metrics:
    exploration_time: 10.0
    exploration_cost: 1.0
    exploration_efficiency: 100.0
    map_completeness: 1.0
    map_quality: 0.72
    explorable_area: 100.0
    explored_area: 100.0
    map_error: 28.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  The centre of G cell (X, Y) lies in 2 m cell (X // 2, Y // 2). Cells with X or Y in {0, 1, 8, 9}
  take a border cell's class: OCCUPIED; the 6 x 6 cells with X, Y in 2..7 take FREE. All 100
  cells are known. Marked OCCUPIED: 100 - 36 = 64; truly OCCUPIED among them: the 36 ring cells;
  so 28 FREE cells (the ring x or y in {1, 8} inside the walls: 64 - 36) are wrong. The 36 marked
  FREE are right. The map covers exactly [0, 10] x [0, 10]: nothing beyond G.
  K ∩ E = 100 >= 99: reached at 10 s. robot_0 moves in a straight line at 0.1 m/s from t = 0 (pose (1.5, 1.5) at t = 0, the
  next pose already 5 m away), so t0 = 0 and the path length between t0 and t is 0.1 * t m.
  exploration_time = 10; cost = 1.0; efficiency = 100; completeness = 1; map_error = 28;
  quality = (100 - 28)/100 = 0.72.
