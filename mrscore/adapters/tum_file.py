"""TUM RGB-D trajectory files: ``timestamp tx ty tz qx qy qz qw`` a line (seconds, metres,
unit quaternion), fields separated by blanks, ``#`` starts a comment."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mrscore.adapters._scan import read_numbers, read_table
from mrscore.adapters.poses import (
    FileFormat,
    ReadOptions,
    first_row,
    make_trajectory,
    planarity_warning,
    write_rows,
)
from mrscore.errors import AdapterError
from mrscore.trajectories.trajectory import PoseSource, Trajectory

RULE = "a TUM line has 8 numbers (timestamp tx ty tz qx qy qz qw)"


def read_tum(
    path: str | Path, *, source: PoseSource = "ground_truth", allow_unsorted: bool = False
) -> Trajectory:
    """Read a TUM RGB-D trajectory file.

    Raises:
        AdapterError: a missing file, a line without 8 numbers, a field that is not a number,
            NaN poses, stamps that do not increase, or a file without poses.
    """
    p = Path(path)
    table = read_numbers(p, read_table(p, "TUM trajectory"), ncols=8, rule=RULE)
    if table.values.shape[0] == 0:
        raise AdapterError(f"{p}: holds no poses; {RULE}, one line per pose")
    # One contiguous array per field: the element-wise work below is then several times
    # faster than on the strided columns of a row-major table.
    t, x, y, z, qx, qy, qz, qw = (np.ascontiguousarray(c) for c in table.values.T)
    # quaternion_yaw and quaternion_tilt_cos, term by term, sharing the squares.
    sx, sy, sz, sw = qx * qx, qy * qy, qz * qz, qw * qw
    n2 = sx + sy + sz + sw
    if not bool(n2.all()):  # also 0 for tiny quaternions
        zero_q = (qx == 0) & (qy == 0) & (qz == 0) & (qw == 0)
        if bool(zero_q.any()):
            raise AdapterError(
                f"{p}:{table.line_of(int(np.argmax(zero_q)))}: the quaternion qx qy qz qw is "
                "all zeros; write a unit quaternion (0 0 0 1 for no rotation)"
            )
    traj = make_trajectory(
        p,
        t,
        x,
        y,
        np.arctan2(2.0 * (qw * qz + qx * qy), sw + sx - sy - sz),
        line_of=table.line_of,
        source=source,
        allow_unsorted=allow_unsorted,
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        tilt_cos = 1.0 - 2.0 * (sx + sy) / n2
    planarity_warning(p, z, tilt_cos)
    return traj


def write_tum(traj: Trajectory, path: str | Path) -> None:
    """Write ``traj`` as a TUM file (z = 0, quaternion of the yaw about z), with the shortest
    digits that :func:`read_tum` reads back to the same numbers."""
    half = traj.yaw_rad / 2.0
    table = np.zeros((len(traj), 8), dtype=np.float64)
    table[:, 0] = traj.t_s
    table[:, 1:3] = traj.xy_m
    table[:, 6] = np.sin(half)
    table[:, 7] = np.cos(half)
    write_rows(Path(path), "# timestamp tx ty tz qx qy qz qw\n", table, " ")


def _read(path: Path, options: ReadOptions) -> Trajectory:
    return read_tum(path, source=options.source, allow_unsorted=options.allow_unsorted)


def _sniff(head: bytes) -> bool:
    row = first_row(head)
    return row is not None and b"," not in row and len(row.split()) == 8


FORMAT = FileFormat(read=_read, suffixes=(".tum",), sniff=_sniff)
