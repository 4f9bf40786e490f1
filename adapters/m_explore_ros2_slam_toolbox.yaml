kind: adapter_profile
spec_version: 1
name: m_explore_ros2_slam_toolbox
stack: "ROS 2 (Humble or later): m-explore-ros2 (explore_lite + multirobot_map_merge) with slam_toolbox per robot"
ros: 2
description: >
  Each robot runs slam_toolbox in its namespace and publishes nav_msgs/msg/OccupancyGrid on
  /<robot>/map (slam_toolbox publishes full maps, no update patches). The ROS 2 port of
  multirobot_map_merge publishes the merged map on /map. Poses are the SLAM estimate from
  /tf (with /tf_static), composing <robot>/map -> <robot>/odom -> <robot>/base_link; frame
  names with the robot namespace as prefix are assumed. Bags may be sqlite3 (.db3) or mcap
  folders. Header stamps are used (use_sim_time recordings carry simulated time).
maps:
  - topic: "/{robot}/map"
    role: per_robot
    required: false
  - topic: "/map"
    role: merged
    required: false
poses:
  - topic: "/tf"
    type: tf
    parent_frame: "{robot}/map"
    child_frame: "{robot}/base_link"
    source: estimate
clock: header
