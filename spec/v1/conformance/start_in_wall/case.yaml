kind: conformance_case
spec_version: 1
id: start_in_wall
title: 'the only start pose lies in a wall: nothing is explorable'
covers:
- an empty explorable region is an error
description: |
  The setup's start pose (0.5, 0.5) lies in the room's corner wall.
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
  error: true
derivation: |
  S = {(0, 0)}, an OCCUPIED cell: no FREE cell is 4-connected to S, so E is empty and
  P = 0. c(t) = M/P is undefined and so are all the map metrics: the scorer must refuse the
  input with an error (the setup is wrong), not return numbers.
