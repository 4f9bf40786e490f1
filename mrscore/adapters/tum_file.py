"""TUM RGB-D trajectory files: ``timestamp tx ty tz qx qy qz qw`` a line (seconds, metres,
unit quaternion), fields separated by blanks, ``#`` starts a comment.

A large regular file (the files recorders write) is reduced batch by batch as pyarrow parses
it (:func:`_read_regular_tum`): the scorer benchmark's fresh ``mrscore score`` of a million
poses takes about 20 % longer, and 100 MB more memory, when the whole table is built first.
Every other file is read by :func:`mrscore.adapters._scan.read_numbers`, as the other text
formats are.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mrscore.adapters import _scan
from mrscore.adapters._scan import (
    Buffer,
    NotRegularError,
    data_start,
    read_numbers,
    read_table,
    regular_batches,
    row_capacity,
)
from mrscore.adapters.poses import (
    FileFormat,
    ReadOptions,
    first_row,
    make_trajectory,
    planarity_warning,
    trajectory_from_xy,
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
    buf = read_table(p, "TUM trajectory")
    regular = len(buf) >= _scan.ARROW_AFTER_BYTES
    if regular:
        fast = _read_regular_tum(p, buf, source, allow_unsorted)
        if fast is not None:
            return fast
    table = read_numbers(p, buf, ncols=8, rule=RULE, regular=not regular)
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


def _read_regular_tum(
    p: Path, buf: Buffer, source: PoseSource, allow_unsorted: bool
) -> Trajectory | None:
    """:func:`read_tum` of a large regular file (every line a row of finite numbers separated
    by one blank), each batch of rows reduced to stamps, positions and yaws while it is in the
    cache, so that no table of all the numbers is made: with the same checks, messages,
    warnings and numbers as the general path (the same expressions, term by term). None
    when the file is not regular: it is then read by the general path."""
    pos = data_start(buf, 0)
    cap = row_capacity(buf, pos, 8)
    t = np.empty(cap, dtype=np.float64)
    xy = np.empty((cap, 2), dtype=np.float64)
    yaw = np.empty(cap, dtype=np.float64)
    rows, zero_row = 0, -1
    cos_min: list[float] = []  # per batch, the smallest cosine of the tilt (no NaN)
    z_range: list[float] = []
    try:
        for ts, x, y, z, qx, qy, qz, qw in regular_batches(buf, pos, 8, False):
            end = rows + ts.shape[0]
            t[rows:end] = ts
            xy[rows:end, 0] = x
            xy[rows:end, 1] = y
            sx, sy, sz, sw = qx * qx, qy * qy, qz * qz, qw * qw
            n2 = sx + sy + sz + sw
            if zero_row < 0 and not bool(n2.all()):
                zero = (qx == 0) & (qy == 0) & (qz == 0) & (qw == 0)
                if bool(zero.any()):
                    zero_row = rows + int(np.argmax(zero))
            np.arctan2(2.0 * (qw * qz + qx * qy), sw + sx - sy - sz, out=yaw[rows:end])
            with np.errstate(divide="ignore", invalid="ignore"):
                # min(1 - r) is 1 - max(r): rounding keeps the order of the values.
                cos_min.append(1.0 - float(np.fmax.reduce(2.0 * (sx + sy) / n2)))
            z_range += [float(z.min()), float(z.max())]
            rows = end
    except NotRegularError:
        return None
    first_line = buf[:pos].count(b"\n") + 1
    if zero_row >= 0:
        raise AdapterError(
            f"{p}:{first_line + zero_row}: the quaternion qx qy qz qw is all zeros; write a "
            "unit quaternion (0 0 0 1 for no rotation)"
        )
    traj = trajectory_from_xy(
        p,
        t[:rows],
        xy[:rows],
        yaw[:rows],
        first_line=first_line,
        source=source,
        allow_unsorted=allow_unsorted,
    )
    planarity_warning(p, np.array(z_range), np.array(cos_min), stacklevel=4)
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
