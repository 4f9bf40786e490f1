"""Trajectory files: TUM, KITTI, EuRoC, CSV and Parquet, read into planar trajectories.

Every reader returns a :class:`~mrscore.trajectories.trajectory.Trajectory` of planar poses
(:mod:`mrscore.adapters.poses` says how they are projected and checked). Each format is one
module (:mod:`~mrscore.adapters.tum_file`, :mod:`~mrscore.adapters.kitti_file`,
:mod:`~mrscore.adapters.euroc_file`, :mod:`~mrscore.adapters.csv_file`,
:mod:`~mrscore.adapters.parquet_file`) registered in
:data:`~mrscore.adapters.trajectory_formats.TRAJECTORY_FORMATS`; this module gathers their
names.

Errors name the file and line and quote the format rule that was broken, for example
``poses.tum:17: a TUM line has 8 numbers (timestamp tx ty tz qx qy qz qw), found 7``.
Time stamps must increase strictly; ``allow_unsorted=True`` sorts them instead and drops
repeated stamps (the first pose of a stamp is kept).
"""

from __future__ import annotations

from mrscore.adapters.csv_file import (
    COLUMN_ALIASES,
    TimeUnit,
    problem_columns,
    read_csv,
    write_csv,
)
from mrscore.adapters.euroc_file import read_euroc
from mrscore.adapters.kitti_file import read_kitti
from mrscore.adapters.parquet_file import read_parquet, write_parquet
from mrscore.adapters.poses import (
    MAX_TILT_DEG,
    MAX_Z_SPAN_M,
    AdapterWarning,
    make_trajectory,
    quaternion_yaw,
)
from mrscore.adapters.trajectory_formats import (
    TRAJECTORY_FORMATS,
    TrajectoryFormat,
    detect_format,
    read_trajectory,
)
from mrscore.adapters.tum_file import read_tum, write_tum

__all__ = [
    "COLUMN_ALIASES",
    "MAX_TILT_DEG",
    "MAX_Z_SPAN_M",
    "TRAJECTORY_FORMATS",
    "AdapterWarning",
    "TimeUnit",
    "TrajectoryFormat",
    "detect_format",
    "make_trajectory",
    "problem_columns",
    "quaternion_yaw",
    "read_csv",
    "read_euroc",
    "read_kitti",
    "read_parquet",
    "read_trajectory",
    "read_tum",
    "write_csv",
    "write_parquet",
    "write_tum",
]
