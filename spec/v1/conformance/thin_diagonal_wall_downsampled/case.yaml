kind: conformance_case
spec_version: 1
id: thin_diagonal_wall_downsampled
title: a one-pixel diagonal wall at 0.5 m stays closed at 1 m
covers:
- resampling keeps thin diagonal walls
- walls 8-adjacent to E count
description: |
  The ground truth is a 0.5 m raster: a one-pixel ring and a one-pixel diagonal
  wall of pixels (column c, row c - 1) counted from the bottom-left, which crosses every 1 m cell
  it touches with a single pixel. Scored at 1 m, the wall must still close the upper-left part
  where the robot starts.
inputs:
  setup: setup.yaml
  ground_truth_picture: |
    ####################
    #..................#
    #.................##
    #................#.#
    #...............#..#
    #..............#...#
    #.............#....#
    #............#.....#
    #...........#......#
    #..........#.......#
    #.........#........#
    #........#.........#
    #.......#..........#
    #......#...........#
    #.....#............#
    #....#.............#
    #...#..............#
    #..#...............#
    #.#................#
    ####################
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
      #########?
      #.......#?
      #......##?
      #.....##??
      #....##???
      #...##????
      #..##?????
      #.##??????
      ###???????
      ??????????
expected:
  status: success
  metrics:
    exploration_time: 10.0
    exploration_cost: 1.0
    exploration_efficiency: 60.0
    map_completeness: 1.0
    map_quality: 1.0
    explorable_area: 60.0
    explored_area: 60.0
    map_error: 0.0
derivation: |
  Pixels (row p, column p + 1), p = 0..18, from the bottom-left. Pixel row 2R lies in
  cell row R, column 2R + 1 in cell column R: cell (x = R, y = R). Pixel row 2R + 1, column
  2R + 2: cell (x = R + 1, y = R). Each of these cells holds one wall pixel out of four; a cell
  crossed by a one-pixel wall is OCCUPIED, so G is the ring plus the staircase x = y (8 inside
  cells) and x = y + 1 (7 inside cells, y = 1..7).
  Start cell (1, 3), above the staircase (x < y). FREE cells 4-connected to it: x < y with
  1 <= x, y <= 8: 28 (C(8, 2)). OCCUPIED cells 8-adjacent to them: the 8 cells x = y (e.g. (R, R)
  touches (R, R+1)); the 7 cells (R+1, R), each diagonal to the free (R, R+1); on the ring,
  x = 0 for y = 1..9 (9) and y = 9 for x = 0..8 (9), (0, 9) counted once: 17.
  E = 28 + 8 + 7 + 17 = 60, P = 60 m2.
  The merged map at 10 s holds exactly E with G's classes: 60 known cells of E, no error.
  ceil(0.99 * 60) = ceil(59.4) = 60: reached at 10 s. robot_0 drives up at 0.1 m/s from t = 0:
  t0 = 0, cost 1.0 m. exploration_time = 10; efficiency = 60; completeness = 1; quality = 1.
reading: |
  How a thin wall is kept is read as: a scoring cell is OCCUPIED when any of the
  ground-truth pixels it contains is OCCUPIED (every pixel of a one-pixel wall makes its cell a
  wall). A rule that keeps only a diagonal chain (x = y) would also be "closed" and give
  E = 28 + 8 + 17 = 53.
