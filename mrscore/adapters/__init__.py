"""Adapters: foreign logs into mrscore's terms.

- :mod:`~mrscore.adapters.map_server`: map_server YAML + image maps.
- :mod:`~mrscore.adapters.trajectory_files`: TUM, KITTI, EuRoC, CSV and Parquet trajectories.
- :mod:`~mrscore.adapters.bags`: ROS 1 and ROS 2 bags (maps, poses, TF) through ``rosbags``.
- :mod:`~mrscore.adapters.profile`: adapter profiles, which topics and files hold what.
- :mod:`~mrscore.adapters.ingest`: all of it into one foreign RunLog.
- :mod:`~mrscore.scoring.foreign`: resolve, ingest and score in one call (``mrscore score``).

The submodules are imported on use: reading a trajectory file does not import ``rosbags``.
"""

__all__ = ["bags", "foreign", "ingest", "map_server", "profile", "trajectory_files"]
