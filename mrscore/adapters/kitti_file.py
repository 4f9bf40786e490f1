"""KITTI odometry pose files: one 3x4 matrix [R | t] a line, 12 numbers row by row, without
time stamps."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import numpy.typing as npt

from mrscore.adapters._scan import read_numbers, read_table
from mrscore.adapters.poses import (
    FileFormat,
    ReadOptions,
    first_row,
    make_trajectory,
    planarity_warning,
)
from mrscore.errors import AdapterError
from mrscore.trajectories.trajectory import PoseSource, Trajectory

RULE = "a KITTI line has 12 numbers (the 3x4 pose matrix, row by row)"


def read_kitti(
    path: str | Path,
    *,
    rate_hz: float | None = None,
    timestamps: str | Path | npt.ArrayLike | None = None,
    source: PoseSource = "ground_truth",
    allow_unsorted: bool = False,
) -> Trajectory:
    """Read a KITTI odometry pose file.

    KITTI files carry no time stamps: give either ``timestamps`` (a ``times.txt`` file with
    one time in seconds a line, or an array) or ``rate_hz`` (poses ``i / rate_hz`` seconds
    apart, from 0). KITTI's camera frame has z forward and y down, but pose files are often
    written in other conventions; the planar projection here takes x, y from the translation
    and yaw about z from the rotation as written.

    Raises:
        AdapterError: neither or both of ``rate_hz`` and ``timestamps``, a line without 12
            numbers, a times file of another length, or invalid poses.
    """
    p = Path(path)
    if (rate_hz is None) == (timestamps is None):
        raise AdapterError(
            f"{p}: KITTI pose files carry no time stamps; give either a times file or a "
            "rate in Hz (exactly one of them)"
        )
    if rate_hz is not None and not (rate_hz > 0 and math.isfinite(rate_hz)):
        raise AdapterError(f"{p}: rate_hz = {rate_hz!r}: must be a positive number of hertz")
    table = read_numbers(p, read_table(p, "KITTI pose"), ncols=12, rule=RULE)
    v = table.values
    n = v.shape[0]
    if n == 0:
        raise AdapterError(f"{p}: holds no poses; {RULE}, one line per pose")
    if rate_hz is not None:
        t = np.arange(n, dtype=np.float64) / rate_hz
    elif isinstance(timestamps, str | Path):
        tp = Path(timestamps)
        rule = "a times file has one number (seconds) a line"
        t = read_numbers(tp, read_table(tp, "KITTI times"), ncols=1, rule=rule).values[:, 0]
    else:
        t = np.asarray(timestamps, dtype=np.float64).reshape(-1)
    if t.shape[0] != n:
        raise AdapterError(
            f"{p}: {n} poses but {t.shape[0]} time stamps; give one time stamp per pose"
        )
    # R = v[:, [0,1,2],[4,5,6],[8,9,10]], t = v[:, 3], v[:, 7], v[:, 11]
    traj = make_trajectory(
        p,
        t,
        v[:, 3],
        v[:, 7],
        np.arctan2(v[:, 4], v[:, 0]),
        line_of=table.line_of,
        source=source,
        allow_unsorted=allow_unsorted,
    )
    planarity_warning(p, v[:, 11], v[:, 10])
    return traj


def _read(path: Path, options: ReadOptions) -> Trajectory:
    return read_kitti(
        path,
        rate_hz=options.rate_hz,
        source=options.source,
        allow_unsorted=options.allow_unsorted,
    )


def _sniff(head: bytes) -> bool:
    row = first_row(head)
    return row is not None and b"," not in row and len(row.split()) == 12


FORMAT = FileFormat(read=_read, suffixes=(".kitti",), sniff=_sniff)
