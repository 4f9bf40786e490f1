kind: adapter_profile
spec_version: 1
name: stage
stack: "Stage simulator through stage_ros (ROS 1), several robots"
ros: 1
description: >
  stage_ros namespaces robots robot_0, robot_1, ... when a world holds more than one and
  publishes for each nav_msgs/Odometry on /robot_N/base_pose_ground_truth (the simulator's
  true pose, read as ground truth) and /robot_N/odom (odometry, read as the estimate).
  Maps come from each robot's SLAM on /robot_N/map and, when a merger runs, /map. Stage's
  world frame is assumed to be the ground truth frame. Record time is used as the clock,
  since stage_ros stamps with simulated time and bags of it are recorded with /clock.
robot_pattern: "robot_[0-9]+"
maps:
  - topic: "/{robot}/map"
    role: per_robot
    required: false
  - topic: "/map"
    role: merged
    required: false
poses:
  - topic: "/{robot}/base_pose_ground_truth"
    type: odometry
    source: ground_truth
  - topic: "/{robot}/odom"
    type: odometry
    source: estimate
    required: false
clock: record
