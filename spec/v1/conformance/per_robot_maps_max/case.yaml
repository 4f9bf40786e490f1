kind: conformance_case
spec_version: 1
id: per_robot_maps_max
title: 'per-robot maps: c(t) is the best robot''s, not the union'
covers:
- c(t) = max over robots
- 'end map at t_end: the robot with the highest coverage'
- t0 the earliest over robots
- cost summed over robots
description: |
  Two robots with their own maps and no merged map. At 10 s their maps together
  cover the room, but neither alone reaches 90 %; robot_1 alone reaches it at 15 s. robot_0's
  map becomes complete at 20 s, after the end.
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
  maps:
  - robot: robot_0
    t_s: 10.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ######????
      #.....????
      #.....????
      #.....????
      #.....????
      #.....????
      #.....????
      #.....????
      #.....????
      ######????
  - robot: robot_0
    t_s: 20.0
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
  - robot: robot_1
    t_s: 10.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ?????#####
      ?????....#
      ?????....#
      ?????....#
      ?????....#
      ?????....#
      ?????....#
      ?????....#
      ?????....#
      ?????#####
  - robot: robot_1
    t_s: 15.0
    resolution_m: 1.0
    origin: [0.0, 0.0, 0.0]
    grid: |
      ##########
      #........#
      #........#
      #........#
      #........#
      ?........#
      ?........#
      ?........#
      ?........#
      ?#########
expected:
  status: success
  metrics:
    exploration_time: 15.0
    exploration_cost: 2.5
    exploration_efficiency: 38.0
    map_completeness: 0.95
    map_quality: 0.95
    explorable_area: 100.0
    explored_area: 95.0
    map_error: 0.0
    robot_distance/robot_0: 1.5
    robot_distance/robot_1: 1.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  t0: robot_0 moves from its first pose on (t0 = 0); robot_1 waits until 5 s. t0 = min = 0.
  Target 0.9: 90 cells. robot_0: 60 cells (x <= 5) at 10 s, 100 at 20 s. robot_1: 50 cells
  (x >= 5) at 10 s, 95 at 15 s (all but x = 0, y = 0..4). c(10) = max(60, 50)/100 = 0.6 (the
  union, 100 cells, is not used); c(15) = max(60, 95)/100 = 0.95 >= 0.9: reached at 15 s by
  robot_1. t_end = 15 s, exploration_time = 15 s.
  Cost: robot_0 at 0.1 m/s over 0..15 s: 1.5 m; robot_1 at 0.1 m/s over 5..15 s: 1.0 m. 2.5 m.
  End map: no merged map, so the robot map with the highest coverage at t_end: robot_1 (95)
  against robot_0 (60, its 10 s snapshot). M = 95, no error. efficiency = 95/2.5 = 38;
  completeness = quality = 0.95.
reading: |
  The end map with per-robot maps only is read as the robot map with the highest
  coverage at t_end (the same instant as every other metric), not at the log's end.
