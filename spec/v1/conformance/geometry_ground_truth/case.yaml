kind: conformance_case
spec_version: 1
id: geometry_ground_truth
title: a vector ground truth gives the same E as a raster one
covers:
- E from a geometry ground truth
description: |
  The ground truth is a geometry file: a 14 m square with walls 3 m thick, cell
  aligned. Its inside and the inner face of its walls form the same 100-cell E as the room.
inputs:
  setup: setup.yaml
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
      ??????????????
      ??????????????
      ??##########??
      ??#........#??
      ??#........#??
      ??#........#??
      ??#........#??
      ??#........#??
      ??#........#??
      ??#........#??
      ??#........#??
      ??##########??
      ??????????????
      ??????????????
expected:
  status: success
  metrics:
    exploration_time: 10.0
    exploration_cost: 1.0
    exploration_efficiency: 100.0
    map_completeness: 1.0
    map_quality: 1.0
    explorable_area: 100.0
    explored_area: 100.0
    map_error: 0.0
derivation: |
  G at 1 m: the walls cover whole cells (edges on integer metres, 3 cells thick), so
  the cells with x or y in 0..2 or 11..13 are OCCUPIED and the 8 x 8 cells x, y in 3..10 FREE.
  Start cell (3, 3). E = the 64 FREE cells + the OCCUPIED cells 8-adjacent to them, the ring
  x or y in {2, 11} within 2..11: 10 * 10 - 8 * 8 = 36. E = 100, P = 100 m2.
  The map at 10 s knows exactly those 100 cells with G's classes: reached at 10 s. robot_0
  drives at 0.1 m/s from t = 0: cost 1.0 m. exploration_time 10; efficiency 100;
  completeness = quality = 1.
