# The benchmark of Yan, Fabresse, Laval and Bouraqadi (IROS 2015) as its authors' testbed ran
# it: the paper2015 setups with the testbed's navigation factors switched on (move_base with
# costmaps that mark other robots, explore's 3 s progress timeout, the local planner's
# acceleration limits, a scan-matching pose estimate). paper2015/ stays the idealised reference.
kind: sweep
spec_version: 1
id: paper2015-testbed/sweep-v1
id_template: "paper2015-testbed/{terrain}-n{n}-v1"
title: "Yan et al. 2015 as its testbed ran it: four terrains, fleets of 1 to 30 Pioneer 3-DX robots"
title_template: "paper2015-testbed {terrain}, fleet of {n}"
description: >-
  The paper's benchmark as paper2015/sweep-v1 transcribes it, with the navigation factors of
  the authors' testbed (its move_base, TrajectoryPlannerROS, costmap and explore parameter
  files): robots see the teammates their laser sees within the costmap's 2.5 m obstacle range
  as obstacles and plan with a 0.55 m inflation radius; the local planner's acceleration
  limits are 2.5 m/s2 and 3.2 rad/s2; a goal without progress for 3 s is given up and
  blacklisted. Each robot maps at a scan-matching estimate of its pose (the testbed ran one
  gmapping SLAM per robot), with the simulator's default bounded drift (about 0.05 m and 1
  degree, correlated over 32 s; docs/simulator.md). Everything else is paper2015/sweep-v1: Terrains: the four layouts of the paper's
  Fig. 2 (loop, cross, zigzag, maze) transcribed by hand into exact geometry on the paper's
  8 m lattice, 80 m x 80 m, x and y in [-40, 40] m, obstacles 2 m high. Assumptions of the
  transcription: the outer wall is 0.5 m thick and lines the inside of the extent; loop and
  cross corridors are 8 m wide between wall faces (the cross's blocks span 4..31.5 m from
  the centre); zigzag and maze walls are 0.2 m thick and centred on the 8 m lattice lines,
  so their corridors are 7.8 m wide between faces (7.4 m next to the outer wall); the maze
  walls follow the figure edge by edge. Robot: Pioneer 3-DX, differential drive, 1.2 m/s and
  5.24 rad/s, footprint radius 0.26 m, 2 CPUs and 2 GB RAM; SICK LMS500 with 180 beams over
  180 degrees and the paper's 30 m maximum range (the real LMS500 reaches further); the scan
  rate is not given in the paper, 10 Hz is assumed, and so is a range noise of 0.01 m;
  odometry noise 0.022 m and 0.02 rad as in the paper. Fleet: robot i starts at
  (-38, 38 - 2 i) facing +x; communication range 200 m with obstacles ignored (the paper's
  wired network). Protocol: 99 % explored, 2000 s timeout, 5 runs, 5 Hz monitor, 0.95
  confidence; scored at 0.2 m (the paper's maps were 0.2 m per pixel); fixed seeds.
base:
  description: >-
    One setup of the benchmark of Yan et al. (IROS 2015) with the navigation factors of the
    authors' testbed: the paper's robot, fleet and protocol on one of its four terrains; see
    paper2015-testbed/sweep-v1 for the factors and paper2015/sweep-v1 for the transcription
    of the terrains and the assumptions made.
  robot_types:
    - name: pioneer3dx
      model_name: Pioneer 3-DX
      locomotion:
        model: differential_drive
        max_linear_speed_m_s: 1.2
        max_angular_speed_rad_s: 5.24
        footprint_radius_m: 0.26
      computing: {cpus: 2, ram_gb: 2.0}
      laser:
        model_name: SICK LMS500
        beams: 180
        field_of_view_deg: 180.0
        max_range_m: 30.0
        rate_hz: 10.0
        range_noise_std_m: 0.01
      odometry_noise: {position_std_m: 0.022, rotation_std_rad: 0.02}
      localization: scan_matching
      scan_matching:
        drift_std_m_per_sqrt_s: 0.0125
        drift_std_rad_per_sqrt_s: 0.004375
        correction_time_s: 32.0
      navigation:
        progress_timeout_s: 3.0
        max_linear_accel_m_s2: 2.5
        max_angular_accel_rad_s2: 3.2
        peers_as_obstacles: true
        obstacle_range_m: 2.5
        inflation_radius_m: 0.55
  fleet:
    groups:
      - {robot_type: pioneer3dx, count: 1}
    start:
      kind: line
      first: {x_m: -38.0, y_m: 38.0, yaw_rad: 0.0}
      step_x_m: 0.0
      step_y_m: -2.0
      max_robots: 30
    communication: {model: disc, range_m: 200.0}
  environment:
    extent: {x_min_m: -40.0, y_min_m: -40.0, x_max_m: 40.0, y_max_m: 40.0}
    ground_truth: {kind: geometry, file: mrscore:paper2015/terrains/loop.geometry.yaml}
    obstacle_height_m: 2.0
  protocol:
    target_explored_fraction: 0.99
    timeout_s: 2000.0
    runs: 5
    sampling_rate_hz: 5.0
    confidence_level: 0.95
    scoring_resolution_m: 0.2
    seeds: [2015, 2016, 2017, 2018, 2019]
axes:
  - name: terrain
    values:
      loop: {environment: {ground_truth: {kind: geometry, file: mrscore:paper2015/terrains/loop.geometry.yaml}}}
      cross: {environment: {ground_truth: {kind: geometry, file: mrscore:paper2015/terrains/cross.geometry.yaml}}}
      zigzag: {environment: {ground_truth: {kind: geometry, file: mrscore:paper2015/terrains/zigzag.geometry.yaml}}}
      maze: {environment: {ground_truth: {kind: geometry, file: mrscore:paper2015/terrains/maze.geometry.yaml}}}
  - name: n
    path: fleet.groups.0.count
    range: {start: 1, stop: 30, step: 1}
algorithms:
  explorers: [nearest_frontier]
  mergers: [greedy, probabilistic]
