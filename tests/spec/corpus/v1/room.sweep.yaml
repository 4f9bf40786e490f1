kind: sweep
spec_version: 1
id: test/room-sweep-v1
id_template: "test/{terrain}-n{n}-v1"
title: Rooms
description: Two terrains, one to three robots.
base:
  robot_types:
    - name: p3dx
      locomotion: {max_linear_speed_m_s: 1.2, max_angular_speed_rad_s: 5.24, footprint_radius_m: 0.25}
      laser: {model_name: SICK LMS500, beams: 180, field_of_view_deg: 180, max_range_m: 30, rate_hz: 10}
  fleet:
    groups: [{robot_type: p3dx, count: 1}]
    start: {kind: line, first: {x_m: -4, y_m: 4}, step_y_m: -2}
  environment:
    extent: {x_min_m: -5, y_min_m: -5, x_max_m: 5, y_max_m: 5}
    ground_truth: {kind: geometry, file: terrains/room.geometry.yaml}
  protocol: {timeout_s: 600, runs: 2}
axes:
  - name: terrain
    values:
      room: {}
      hall: {environment: {ground_truth: {kind: geometry, file: terrains/hall.geometry.yaml}}}
  - name: n
    path: fleet.groups.0.count
    range: {start: 1, stop: 3}
algorithms:
  explorers: [nearest_frontier]
  mergers: [greedy, probabilistic]
