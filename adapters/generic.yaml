kind: adapter_profile
spec_version: 1
name: generic
stack: "Any stack: per-robot maps and poses under robot namespaces, or plain files"
description: >
  A starting point. Bags: per-robot maps on /<robot>/map, an optional merged map on /map,
  OccupancyGridUpdate patches on the matching map_updates topics, odometry on
  /<robot>/odom (estimate), PoseStamped on /<robot>/pose (estimate) and ground-truth
  odometry on /<robot>/ground_truth; every source is optional, at least one must be found.
  Files: map_server maps maps/<robot>.yaml and map.yaml, trajectories poses/<robot>.* in any
  supported format (TUM, KITTI, EuRoC, CSV, Parquet), read as ground truth. Header stamps.
maps:
  - topic: "/{robot}/map"
    role: per_robot
    updates_topic: "/{robot}/map_updates"
    required: false
  - topic: "/map"
    role: merged
    updates_topic: "/map_updates"
    required: false
poses:
  - topic: "/{robot}/odom"
    type: odometry
    source: estimate
    required: false
  - topic: "/{robot}/pose"
    type: pose_stamped
    source: estimate
    required: false
  - topic: "/{robot}/ground_truth"
    type: odometry
    source: ground_truth
    required: false
files:
  robot_maps: ["maps/{robot}.yaml"]
  merged_map: "map.yaml"
  trajectories: ["poses/{robot}.*"]
clock: header
