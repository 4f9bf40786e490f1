kind: conformance_case
spec_version: 1
id: foreign_map_rotated_resampled
title: a foreign map at 0.5 m, rotated 90 degrees, offset origin
covers:
- nearest-cell resampling of a map with other resolution, origin and yaw
- map_server YAML + PGM as map_saver writes them
description: |
  The merged map is a map_server map (map_merged.yaml + .pgm) at 0.5 m with origin
  (10.25, -0.25, yaw 90 degrees): its image is the room turned a quarter turn. Brought onto G
  it shows the room with a 3 x 3 block unknown and two free cells wrongly marked occupied.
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
    t_s: 30.0
    file: map_merged.yaml
expected:
  status: success
  metrics:
    exploration_time: 30.0
    exploration_cost: 3.0
    exploration_efficiency: 30.333333333333
    map_completeness: 0.91
    map_quality: 0.89
    explorable_area: 100.0
    explored_area: 91.0
    map_error: 2.0
derivation: |
  G is the 10 x 10 room at 1 m: a ring of OCCUPIED cells (x = 0, x = 9, y = 0 or y = 9)
  around 8 x 8 = 64 FREE cells. The start cell (1, 1) is FREE; all 64 FREE cells are
  4-connected to it. Every ring cell is 8-adjacent to an interior FREE cell (a corner such as
  (0, 0) touches (1, 1) diagonally), so E = 64 + 36 = 100 cells and P = 100 m2.
  Resampling: a map cell (column c, row r from the image's bottom) has its centre at map-frame
  ((c + 0.5) * 0.5, (r + 0.5) * 0.5); with yaw 90 degrees the world point is
  x = 10.25 - (r + 0.5) * 0.5, y = -0.25 + (c + 0.5) * 0.5. The centre of G cell (X, Y),
  (X + 0.5, Y + 0.5), therefore falls in the middle of map cell c = 2Y + 1, r = 19 - 2X
  (no boundary case). The map was drawn so that these cells give: the room's classes, except the
  cells X, Y in 6..8 (9 cells) UNKNOWN and the FREE cells (3, 3) and (4, 6) OCCUPIED. No known
  map cell lies beyond G: the G-lattice cells just outside (centres at -0.5 or 10.5) fall
  outside the 21 x 21 map.
  K ∩ E = 100 - 9 = 91 cells; 2 of them differ from G. Target 0.9: ceil(0.9 * 100) = 90 <= 91,
  reached at the snapshot, 30 s. robot_0 moves in a straight line at 0.1 m/s from t = 0 (pose (1.5, 1.5) at t = 0, the
  next pose already 5 m away), so t0 = 0 and the path length between t0 and t is 0.1 * t m.
  exploration_time = 30 s; cost = 3.0 m; M = 91 m2; efficiency = 91/3 = 30.3333...;
  completeness = 0.91; map_error = 2; quality = (91 - 2)/100 = 0.89.
reading: |
  The YAML stores the yaw as map_saver prints it, 1.570796 (6 decimals), not pi/2;
  the 3e-7 rad difference moves no centre across a cell boundary.
