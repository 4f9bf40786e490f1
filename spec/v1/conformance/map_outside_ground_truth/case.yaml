kind: conformance_case
spec_version: 1
id: map_outside_ground_truth
title: a map that lies entirely outside the ground truth
covers:
- known cells beyond G are errors
- map quality can be negative
description: |
  The merged map is 3 x 3 FREE cells at 1 m with origin (20, 20): nothing of it
  falls on the terrain (for example a map given in the wrong frame).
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
    origin: [20.0, 20.0, 0.0]
    grid: |
      ...
      ...
      ...
expected:
  status: failed
  metrics:
    exploration_time: 100.0
    exploration_cost: 4.0
    exploration_efficiency: 0.0
    map_completeness: 0.0
    map_quality: -0.09
    explorable_area: 100.0
    explored_area: 0.0
    map_error: 9.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  K ∩ E is empty: M = 0, never reached: failed; t_end = 40 s (log's last instant); exploration_time
  censored at 100 s; cost 4.0 m (0.1 m/s from t0 = 0); efficiency 0; completeness 0.
  The 9 known cells lie beyond G's extent (cells (20..22, 20..22) of G's lattice extended):
  9 errors. quality = (0 - 9 * 1)/100 = -0.09.
reading: |
  Read by the definitions (a known cell outside G's extent is an error), this is a
  value, not an error. A scorer may add a warning that the map is probably in the wrong frame.
