kind: conformance_case
spec_version: 1
id: free_area_basis
title: 'area basis free: walls are not part of P'
covers:
- area_basis free
description: |
  The protocol selects the free-only area basis. The merged map knows the 64
  inside cells (one wrong) and none of the walls.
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
      ??????????
      ?........?
      ?........?
      ?........?
      ?........?
      ?...#....?
      ?........?
      ?........?
      ?........?
      ??????????
expected:
  status: success
  metrics:
    exploration_time: 10.0
    exploration_cost: 1.0
    exploration_efficiency: 64.0
    map_completeness: 1.0
    map_quality: 0.984375
    explorable_area: 64.0
    explored_area: 64.0
    map_error: 1.0
derivation: |
  Free basis: E = the FREE cells 4-connected to S = the 64 inside cells, P = 64 m2.
  The map knows those 64, with FREE (4, 4) marked OCCUPIED: M = 64. ceil(0.99 * 64) =
  ceil(63.36) = 64: reached at 10 s. robot_0 moves in a straight line at 0.1 m/s from t = 0 (pose (1.5, 1.5) at t = 0, the
  next pose already 5 m away), so t0 = 0 and the path length between t0 and t is 0.1 * t m.
  exploration_time = 10; cost = 1.0; efficiency = 64; completeness = 1; map_error = 1;
  quality = (64 - 1)/64 = 0.984375.
