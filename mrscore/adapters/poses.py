"""What every trajectory reader shares: the planar projection, the checks of the poses, the
planarity warning, and the types a reader is registered with
(:data:`mrscore.adapters.trajectory_formats.TRAJECTORY_FORMATS`).

The planar projection keeps x and y of the position and the yaw about the world z axis,
``yaw = atan2(2 (w z + x y), w² + x² − y² − z²)`` for a quaternion (x, y, z, w); z, roll and
pitch are dropped. A trajectory that is far from planar (tilted by more than
:data:`MAX_TILT_DEG` or spanning more than :data:`MAX_Z_SPAN_M` in z) is read, with an
:class:`AdapterWarning`, because a path length measured in the plane would then be wrong.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from mrscore.errors import AdapterError
from mrscore.trajectories.trajectory import PoseSource, Trajectory

#: A trajectory tilted more than this from the plane triggers an :class:`AdapterWarning`.
MAX_TILT_DEG = 20.0
#: A trajectory whose z spans more than this triggers an :class:`AdapterWarning`.
MAX_Z_SPAN_M = 2.0


class AdapterWarning(UserWarning):
    """A foreign log was read, but something in it deserves a look (e.g. not planar)."""


@dataclass(frozen=True)
class ReadOptions:
    """How a trajectory file is read, whatever its format.

    Attributes:
        source: whether the poses are ground truth or the robot's estimate.
        allow_unsorted: sort by time and drop repeated stamps instead of raising.
        rate_hz: the pose rate of formats without stamps (KITTI).
        columns: which columns hold what, for tables with named columns (CSV, Parquet).
    """

    source: PoseSource = "ground_truth"
    allow_unsorted: bool = False
    rate_hz: float | None = None
    columns: Mapping[str, str] | None = None


@dataclass(frozen=True)
class FileFormat:
    """A trajectory format as ``read_trajectory`` and ``mrscore score --format`` know it.

    Attributes:
        read: reads one file into a trajectory, or raises a one-line ``AdapterError``.
        suffixes: file name suffixes (lower case, with the dot) that name the format for
            ``auto``.
        sniff: for ``auto``: whether the first 64 KiB of a file are of this format, asked when
            several formats share the file's suffix or when no format claims it.
    """

    read: Callable[[Path, ReadOptions], Trajectory]
    suffixes: tuple[str, ...] = ()
    sniff: Callable[[bytes], bool] | None = None


def quaternion_yaw(
    qx: npt.NDArray[np.float64],
    qy: npt.NDArray[np.float64],
    qz: npt.NDArray[np.float64],
    qw: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """Yaw about the world z axis (rad, in (-pi, pi]) of unit or non-unit quaternions (N,)."""
    return np.arctan2(2.0 * (qw * qz + qx * qy), qw * qw + qx * qx - qy * qy - qz * qz)


def quaternion_tilt_cos(
    qx: npt.NDArray[np.float64],
    qy: npt.NDArray[np.float64],
    qz: npt.NDArray[np.float64],
    qw: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """The cosine between body z and world z, R[2, 2] of the normalised rotation (N,)."""
    n2 = qx * qx + qy * qy + qz * qz + qw * qw
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(1.0 - 2.0 * (qx * qx + qy * qy) / n2, dtype=np.float64)


def planarity_warning(
    path: Path,
    z: npt.NDArray[np.float64] | None,
    tilt_cos: npt.NDArray[np.float64] | None,
    stacklevel: int = 3,
) -> None:
    """Warn once if the poses leave the plane (``tilt_cos``: cosine of the tilt per pose);
    ``stacklevel`` points the warning at the caller of the public reader."""
    if z is not None and z.size:
        span = float(np.nanmax(z) - np.nanmin(z))
        if span > MAX_Z_SPAN_M:
            warnings.warn(
                f"{path}: z spans {span:.2f} m (more than {MAX_Z_SPAN_M} m); the trajectory "
                "is projected onto the x-y plane and its path length is measured there",
                AdapterWarning,
                stacklevel=stacklevel,
            )
    if tilt_cos is not None and tilt_cos.size:
        worst = math.degrees(math.acos(max(-1.0, min(1.0, float(np.nanmin(tilt_cos))))))
        if worst > MAX_TILT_DEG:
            warnings.warn(
                f"{path}: poses tilt up to {worst:.1f} deg from the plane (more than "
                f"{MAX_TILT_DEG} deg); only x, y and yaw about z are kept",
                AdapterWarning,
                stacklevel=stacklevel,
            )


def make_trajectory(
    path: str | Path,
    t_s: npt.NDArray[np.float64],
    x_m: npt.NDArray[np.float64],
    y_m: npt.NDArray[np.float64],
    yaw_rad: npt.NDArray[np.float64],
    *,
    line_numbers: npt.NDArray[np.int64] | None = None,
    first_line: int | None = None,
    line_of: Callable[[int], int] | None = None,
    source: PoseSource = "ground_truth",
    allow_unsorted: bool = False,
    what: str = "pose",
) -> Trajectory:
    """Validate arrays of one robot's poses and build a :class:`Trajectory`.

    Args:
        path: the file the poses come from (for messages).
        t_s, x_m, y_m, yaw_rad: float64 arrays (N,): seconds, metres, radians.
        line_numbers: int64 (N,), where each pose is in the file (messages say "line N",
            otherwise "pose N", 1-based).
        first_line: without ``line_numbers``, the poses are the consecutive lines from this
            one on.
        line_of: instead of both, the 1-based line of pose ``i`` (asked only for a message).
        source: whether the poses are ground truth or the robot's estimate.
        allow_unsorted: sort by time and drop repeated stamps instead of raising.
        what: the word for one pose in messages.

    Raises:
        AdapterError: no poses, a NaN or infinite value, or stamps that do not increase.
    """
    xy = np.empty((t_s.shape[0], 2), dtype=np.float64)
    xy[:, 0] = x_m
    xy[:, 1] = y_m
    return trajectory_from_xy(
        path,
        t_s,
        xy,
        yaw_rad,
        line_numbers=line_numbers,
        first_line=first_line,
        line_of=line_of,
        source=source,
        allow_unsorted=allow_unsorted,
        what=what,
    )


def trajectory_from_xy(
    path: str | Path,
    t_s: npt.NDArray[np.float64],
    xy: npt.NDArray[np.float64],
    yaw_rad: npt.NDArray[np.float64],
    *,
    line_numbers: npt.NDArray[np.int64] | None = None,
    first_line: int | None = None,
    line_of: Callable[[int], int] | None = None,
    source: PoseSource = "ground_truth",
    allow_unsorted: bool = False,
    what: str = "pose",
) -> Trajectory:
    """:func:`make_trajectory` of positions already in one C-contiguous (N, 2) array, which
    the trajectory keeps (unless it is sorted)."""
    where = str(path)

    def loc(i: int) -> str:
        if line_of is not None:
            return f"{where}:{line_of(i)}"
        if line_numbers is not None:
            return f"{where}:{int(line_numbers[i])}"
        if first_line is not None:
            return f"{where}:{first_line + i}"
        return f"{where}: {what} {i + 1}"

    if t_s.shape[0] == 0:
        raise AdapterError(f"{where}: holds no poses; the file must have at least one {what}")
    _check_finite(t_s, xy, yaw_rad, loc, what)
    dt = np.diff(t_s)
    if dt.size and not bool((dt > 0).all()):
        if not allow_unsorted:
            i = int(np.argmin(dt > 0)) + 1
            raise AdapterError(
                f"{loc(i)}: time stamp {float(t_s[i])!r} does not come after "
                f"{float(t_s[i - 1])!r}; stamps must increase strictly: sort the file by "
                "time, or allow unsorted input (--allow-unsorted) to sort it and drop "
                "repeated stamps"
            )
        order = np.argsort(t_s, kind="stable")
        t_sorted = t_s[order]
        keep = np.ones(t_sorted.shape[0], dtype=bool)
        keep[1:] = np.diff(t_sorted) > 0
        order = order[keep]
        t_s, xy, yaw_rad = t_s[order], xy[order], yaw_rad[order]
    return Trajectory(
        t_s=np.ascontiguousarray(t_s, dtype=np.float64),
        xy_m=np.ascontiguousarray(xy, dtype=np.float64),
        yaw_rad=np.ascontiguousarray(yaw_rad, dtype=np.float64),
        source=source,
    )


def _check_finite(
    t_s: npt.NDArray[np.float64],
    xy: npt.NDArray[np.float64],
    yaw_rad: npt.NDArray[np.float64],
    loc: Callable[[int], str],
    what: str,
) -> None:
    """Raise on the first pose with a NaN or infinite value."""
    if all(bool(np.isfinite(a).all()) for a in (t_s, xy, yaw_rad)):
        return
    finite = np.isfinite(t_s) & np.isfinite(xy[:, 0]) & np.isfinite(xy[:, 1])
    finite &= np.isfinite(yaw_rad)
    i = int(np.argmin(finite))
    raise AdapterError(
        f"{loc(i)}: the {what} has a NaN or infinite value; fix or remove that {what}"
    )


def first_row(head: bytes) -> bytes | None:
    """The first line of ``head`` that holds anything but a comment, comment removed and
    stripped (the last line of ``head`` is left out when it may be cut); None when none."""
    for line in head.split(b"\n")[:-1] or head.split(b"\n"):
        stripped = line.split(b"#", 1)[0].strip()
        if stripped:
            return stripped
    return None


def write_rows(path: Path, header: str, table: npt.NDArray[np.float64], sep: str) -> None:
    """Write a header line and the rows of ``table``, each number with the shortest digits
    that read back to the same double (``repr``)."""
    with path.open("w", encoding="ascii") as fh:
        fh.write(header)
        for row in table.tolist():
            fh.write(sep.join(map(repr, row)) + "\n")
