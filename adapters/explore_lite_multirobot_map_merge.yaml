kind: adapter_profile
spec_version: 1
name: explore_lite_multirobot_map_merge
stack: "ROS 1 (Melodic/Noetic): m-explore's explore_lite per robot + multirobot_map_merge"
ros: 1
description: >
  Each robot runs its own SLAM (e.g. gmapping) and explore_lite in its namespace, so its map
  is nav_msgs/OccupancyGrid on /<robot>/map with map_msgs/OccupancyGridUpdate patches on
  /<robot>/map_updates (explore_lite's and map_merge's default topic names "map" and
  "map_updates" under the robot namespace). multirobot_map_merge publishes the fleet map on
  /map (its default merged_map_topic) in its world frame. Robot poses: the estimate from
  /tf, composing <robot>/map -> <robot>/odom -> <robot>/base_link (tf_prefix-style frame
  names are assumed; adjust the frames if your robots use other names); /<robot>/odom is
  read as a second estimate when the tf chain is missing. Header stamps are used. The
  merged map's world frame is assumed to be the ground truth frame only if the robots' initial
  poses were given to map_merge (known_init_poses); otherwise align the maps (--align auto).
robot_pattern: "[A-Za-z][A-Za-z0-9_]*"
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
  - topic: "/tf"
    type: tf
    parent_frame: "{robot}/map"
    child_frame: "{robot}/base_link"
    source: estimate
    required: false
  - topic: "/{robot}/odom"
    type: odometry
    source: estimate
    required: false
clock: header
