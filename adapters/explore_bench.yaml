kind: adapter_profile
spec_version: 1
name: explore_bench
stack: "Explore-Bench (ROS 1): grid-based and Gazebo-based multi-robot exploration benchmark"
ros: 1
description: >
  Assumed layout of an Explore-Bench recording: robots are namespaced robot1, robot2, ...
  and each publishes its gmapping map on /<robot>/map; the fleet map is on /map when a
  merger runs. Ground-truth poses come from the simulator's odometry on /<robot>/odom in
  the world frame (the grid-based simulator has no odometry noise). These topic names are
  assumptions about a typical recording; copy this profile and change the topics when your
  recording differs. Header stamps are used.
robot_pattern: "robot[0-9]+"
maps:
  - topic: "/{robot}/map"
    role: per_robot
    required: false
  - topic: "/map"
    role: merged
    required: false
poses:
  - topic: "/{robot}/odom"
    type: odometry
    source: ground_truth
clock: header
