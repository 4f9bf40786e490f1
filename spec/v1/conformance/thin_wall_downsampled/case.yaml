kind: conformance_case
spec_version: 1
id: thin_wall_downsampled
title: a one-pixel wall at 0.5 m survives scoring at 1 m
covers:
- raster ground truth resampled to the scoring resolution keeps thin walls
description: |
  The ground truth is a 0.5 m raster (20 x 20 pixels): a one-pixel outer ring and a
  one-pixel wall at pixel column 9 (x from 4.5 to 5.0 m) from bottom to top. It is scored at
  1 m. The wall must stay closed; the robot explores the left part.
inputs:
  setup: setup.yaml
  ground_truth_picture: |
    ####################
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
    #........#.........#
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
      #####?????
      #...#?????
      #...#?????
      #...#?????
      #...#?????
      #...#?????
      #...#?????
      #...#?????
      #...#?????
      #####?????
expected:
  status: success
  metrics:
    exploration_time: 10.0
    exploration_cost: 1.0
    exploration_efficiency: 50.0
    map_completeness: 1.0
    map_quality: 1.0
    explorable_area: 50.0
    explored_area: 50.0
    map_error: 0.0
derivation: |
  G at 1 m: each 1 m cell holds 2 x 2 pixels. Pixel column 0 and 19 and pixel rows
  0 and 19 (the ring) fall in cell columns 0 and 9 and cell rows 0 and 9; pixel column 9 falls in
  cell column 4. A cell containing a wall pixel is OCCUPIED (a one-pixel wall crosses it), so G
  is the 10 x 10 ring plus the full column x = 4. Start cell (1, 1).
  FREE cells 4-connected to it: x = 1..3, y = 1..8: 24. OCCUPIED cells 8-adjacent to them:
  column x = 0, y = 0..9 (10; (0, 0) touches (1, 1)), column x = 4, y = 0..9 (10; (4, 0)
  touches (3, 1)), row y = 0 and row y = 9 for x = 1..3 (6). E = 24 + 26 = 50, P = 50 m2.
  The merged map at 10 s knows x = 0..4 with G's classes: 50 cells of E (the cells x <= 4
  outside E do not exist: x = 0..4 is exactly E's columns). ceil(0.99 * 50) = 50: reached at 10 s.
  robot_0 drives up at 0.1 m/s from t = 0: t0 = 0, cost = 1.0 m.
  exploration_time = 10 s; M = 50; efficiency = 50; completeness = 1; quality = 1.
