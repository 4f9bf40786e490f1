kind: conformance_case
spec_version: 1
id: basic_room_success
title: open room, merged map, target reached
covers:
- t0 from motion
- exploration_time
- cost interpolated at the end instant
description: |
  A single robot in an empty 10 m x 10 m room. It waits 5 s, then drives. The
  merged map covers the left half at 10 s and the whole room at 20 s; the log goes on to 25 s.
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
      #####?????
      #....?????
      #....?????
      #....?????
      #....?????
      #....?????
      #....?????
      #....?????
      #....?????
      #####?????
  - robot: merged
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
expected:
  status: success
  metrics:
    exploration_time: 15.0
    exploration_cost: 5.5
    exploration_efficiency: 18.181818181818
    map_completeness: 1.0
    map_quality: 1.0
    explorable_area: 100.0
    explored_area: 100.0
    map_error: 0.0
    robot_distance/robot_0: 5.5
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  t0: the first pose more than 0.01 m from (1.5, 1.5) is the one at 15 s; the last pose before
  it is at 5 s, so t0 = 5 s.
  Coverage: the 10 s snapshot knows columns x = 0..4, 50 cells, c = 0.50; the 20 s snapshot
  knows all 100 cells. Target 0.99: ceil(0.99 * 100) = 99 cells, first reached at t = 20 s.
  t_end = 20 s. exploration_time = 20 - 5 = 15 s.
  Cost: 5 s -> 15 s from x = 1.5 to 5.5: 4 m; 15 s -> 20 s is half of the 3 m leg 15 s -> 25 s:
  1.5 m. Cost = 5.5 m (all of it robot_0's).
  M(t_end) = 100 m2; efficiency = 100 / 5.5 = 18.181818... m2/m; completeness = 100/100 = 1;
  no cell differs from G, quality = 1.
