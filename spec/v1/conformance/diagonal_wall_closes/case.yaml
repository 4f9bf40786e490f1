kind: conformance_case
spec_version: 1
id: diagonal_wall_closes
title: a one-pixel anti-diagonal wall closes the region
covers:
- 'E: FREE cells 4-connected to S'
- walls 8-adjacent to E count
- whole-cell target ceil(target*|E|)
- all metrics at the reach instant
description: |
  The room is cut by a one-cell anti-diagonal wall x + y = 9. A robot cannot pass
  between two diagonally touching wall cells, so the robot's side is closed: the far side is not
  explorable. The merged map knows all of the robot's side but one cell at 15 s, all of it at
  20 s.
inputs:
  setup: setup.yaml
  ground_truth_picture: |
    ##########
    ##.......#
    #.#......#
    #..#.....#
    #...#....#
    #....#...#
    #.....#..#
    #......#.#
    #.......##
    ##########
  trajectories:
  - robot: robot_0
    source: ground_truth
    file: robot_0.tum
  maps:
  - robot: merged
    t_s: 15.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ??????????
      ##????????
      #.#???????
      #..#??????
      #...#?????
      #...?#????
      #.....#???
      #......#??
      #.......#?
      #########?
  - robot: merged
    t_s: 20.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ??????????
      ##????????
      #.#???????
      #..#??????
      #...#?????
      #....#????
      #.....#???
      #......#??
      #.......#?
      #########?
expected:
  status: success
  metrics:
    exploration_time: 20.0
    exploration_cost: 2.0
    exploration_efficiency: 26.5
    map_completeness: 1.0
    map_quality: 1.0
    explorable_area: 53.0
    explored_area: 53.0
    map_error: 0.0
derivation: |
  G: the room's ring plus the cells (x, 9 - x), x = 1..8 (8 cells), OCCUPIED.
  Start cell (1, 1). FREE cells 4-connected to it: x, y >= 1 and x + y <= 8: 7 + 6 + ... + 1 = 28.
  (With 8-connectivity the region would leak through the diagonal, e.g. (4, 4) -> (5, 5).)
  OCCUPIED cells 8-adjacent to those 28: the 8 diagonal cells (each has (x-1, 9-x) or
  (x, 8-x) beside it); on the ring x = 0 the cells y = 0..8 and on y = 0 the cells x = 0..8,
  17 cells ((0, 9) touches only walls, (9, 0) too). E = 28 + 8 + 17 = 53, P = 53 m2.
  Target: ceil(0.99 * 53) = ceil(52.47) = 53 cells. At 15 s the map knows 52 (cell (4, 4)
  unknown): c = 52/53 = 0.981, not reached. At 20 s it knows 53: reached, t_end = 20 s.
  robot_0 moves in a straight line at 0.1 m/s from t = 0 (pose (1.5, 1.5) at t = 0, the
  next pose already 5 m away), so t0 = 0 and the path length between t0 and t is 0.1 * t m.
  exploration_time = 20 s; cost = 2.0 m; M = 53 m2; efficiency = 53 / 2 = 26.5;
  completeness = 53/53 = 1; no error, quality = 1.
