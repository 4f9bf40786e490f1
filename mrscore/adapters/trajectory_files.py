"""Trajectory files: TUM, KITTI, EuRoC, CSV and Parquet, read into planar trajectories.

Every reader returns a :class:`~mrscore.trajectories.trajectory.Trajectory` of planar poses.
The planar projection keeps x and y of the position and the yaw about the world z axis,
``yaw = atan2(2 (w z + x y), w² + x² − y² − z²)`` for a quaternion (x, y, z, w); z, roll and
pitch are dropped. A trajectory that is far from planar (tilted by more than
:data:`MAX_TILT_DEG` or spanning more than :data:`MAX_Z_SPAN_M` in z) is read, with an
:class:`AdapterWarning`, because a path length measured in the plane would then be wrong.

Errors name the file and line and quote the format rule that was broken, for example
``poses.tum:17: a TUM line has 8 numbers (timestamp tx ty tz qx qy qz qw), found 7``.
Time stamps must increase strictly; ``allow_unsorted=True`` sorts them instead and drops
repeated stamps (the first pose of a stamp is kept).
"""

from __future__ import annotations

import math
import mmap
import os
import re
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt

from mrscore.adapters import _scan
from mrscore.adapters._scan import Buffer, ScanResult, scan_numbers
from mrscore.errors import AdapterError
from mrscore.trajectories.trajectory import PoseSource, Trajectory

TrajectoryFormat = Literal["auto", "tum", "kitti", "euroc", "csv", "parquet"]
TimeUnit = Literal["s", "ms", "us", "ns"]

#: A trajectory tilted more than this from the plane triggers an :class:`AdapterWarning`.
MAX_TILT_DEG = 20.0
#: A trajectory whose z spans more than this triggers an :class:`AdapterWarning`.
MAX_Z_SPAN_M = 2.0
#: A large TUM file is parsed by two threads when it has at least this many bytes (and the
#: process may use more than one CPU).
TWO_THREADS_AFTER_BYTES = 32_000_000

_TUM_RULE = "a TUM line has 8 numbers (timestamp tx ty tz qx qy qz qw)"
_KITTI_RULE = "a KITTI line has 12 numbers (the 3x4 pose matrix, row by row)"
_EUROC_RULE = (
    "an EuRoC ground-truth line has at least 8 comma-separated numbers "
    "(timestamp [ns], p_RS_R_x, p_RS_R_y, p_RS_R_z, q_RS_w, q_RS_x, q_RS_y, q_RS_z, ...)"
)
_TIME_SCALE: dict[str, float] = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}

#: Column names recognised in CSV and Parquet headers, per role (compared in lower case,
#: units in brackets and a leading '#' removed).
COLUMN_ALIASES: dict[str, tuple[str, ...]] = {
    "t": ("t", "time", "timestamp", "stamp", "t_s", "time_s", "sec", "seconds"),
    "x": ("x", "tx", "x_m", "pos_x", "p_x", "position_x", "p_rs_r_x"),
    "y": ("y", "ty", "y_m", "pos_y", "p_y", "position_y", "p_rs_r_y"),
    "yaw": ("yaw", "theta", "heading", "yaw_rad", "th"),
    "qx": ("qx", "q_x", "orientation_x", "q_rs_x"),
    "qy": ("qy", "q_y", "orientation_y", "q_rs_y"),
    "qz": ("qz", "q_z", "orientation_z", "q_rs_z"),
    "qw": ("qw", "q_w", "orientation_w", "q_rs_w"),
}
_ROLES = ("t", "x", "y", "yaw", "qx", "qy", "qz", "qw")


class AdapterWarning(UserWarning):
    """A foreign log was read, but something in it deserves a look (e.g. not planar)."""


# --------------------------------------------------------------------------- helpers


def _read_bytes(path: Path, what: str, limit: int = -1) -> bytes:
    """The bytes of ``path`` (its first ``limit`` bytes when ``limit >= 0``)."""
    try:
        with path.open("rb") as fh:
            return fh.read(limit)
    except FileNotFoundError:
        raise AdapterError(
            f"{path}: no such file; give the path of an existing {what} file"
        ) from None
    except IsADirectoryError:
        raise AdapterError(f"{path}: is a folder, not a {what} file") from None
    except OSError as exc:
        raise AdapterError(f"{path}: cannot be read ({exc.strerror})") from None


def _read_table(path: Path, what: str) -> Buffer:
    """The bytes of a table file: a read-only map of a large regular file (no copy of it is
    made in memory, and pages already cached by the system are used as they are), else the
    bytes read. (A mapped file must not be cut shorter while it is read: logs are read once
    they are written.)"""
    try:
        with path.open("rb") as fh:
            size = path.stat().st_size if path.is_file() else 0
            if size >= _scan.ARROW_AFTER_BYTES:
                try:
                    return mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
                except (OSError, ValueError):
                    pass  # a file that cannot be mapped is read
    except OSError:
        pass  # reported by _read_bytes, with the same messages as always
    return _read_bytes(path, what)


def _finish_scan(path: Path, result: ScanResult, buf: Buffer, rule: str) -> None:
    """Convert the fields the compiled scanner left to Python; raise on the first bad one."""
    nrows = result.values.shape[0]
    for row, col, start, end in result.slow:
        if row >= nrows:
            continue  # on the row that had the wrong field count; reported below
        token = buf[start:end]
        try:
            result.values[row, col] = float(token)
        except ValueError:
            shown = token.decode("utf-8", "replace")
            line = int(result.line_numbers[row])
            raise AdapterError(f"{path}:{line}: {shown!r} is not a number; {rule}") from None
    if result.bad_line:
        raise AdapterError(f"{path}:{result.bad_line}: {rule}, found {result.bad_count}")


def quaternion_yaw(
    qx: npt.NDArray[np.float64],
    qy: npt.NDArray[np.float64],
    qz: npt.NDArray[np.float64],
    qw: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """Yaw about the world z axis (rad, in (-pi, pi]) of unit or non-unit quaternions (N,)."""
    return np.arctan2(2.0 * (qw * qz + qx * qy), qw * qw + qx * qx - qy * qy - qz * qz)


def _planarity_warning(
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


def _quaternion_tilt_cos(
    qx: npt.NDArray[np.float64],
    qy: npt.NDArray[np.float64],
    qz: npt.NDArray[np.float64],
    qw: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    # R[2, 2] of the normalised rotation: the cosine between body z and world z.
    n2 = qx * qx + qy * qy + qz * qz + qw * qw
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(1.0 - 2.0 * (qx * qx + qy * qy) / n2, dtype=np.float64)


def _quaternion_trajectory(
    path: Path,
    t_s: npt.NDArray[np.float64],
    xyz_m: npt.NDArray[np.float64],
    quaternion: tuple[npt.NDArray[np.float64], ...],
    result: ScanResult,
    source: PoseSource,
    allow_unsorted: bool,
) -> Trajectory:
    """The trajectory of poses given as positions (N, 3) and quaternions ``(qx, qy, qz, qw)``
    (TUM, EuRoC), with the planarity warning for the caller of the public reader."""
    qx, qy, qz, qw = quaternion
    traj = make_trajectory(
        path,
        t_s,
        xyz_m[:, 0],
        xyz_m[:, 1],
        quaternion_yaw(qx, qy, qz, qw),
        line_numbers=result.lines,
        first_line=result.first_line,
        source=source,
        allow_unsorted=allow_unsorted,
    )
    _planarity_warning(path, xyz_m[:, 2], _quaternion_tilt_cos(qx, qy, qz, qw), stacklevel=4)
    return traj


def make_trajectory(
    path: str | Path,
    t_s: npt.NDArray[np.float64],
    x_m: npt.NDArray[np.float64],
    y_m: npt.NDArray[np.float64],
    yaw_rad: npt.NDArray[np.float64],
    *,
    line_numbers: npt.NDArray[np.int64] | None = None,
    first_line: int | None = None,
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
        source: whether the poses are ground truth or the robot's estimate.
        allow_unsorted: sort by time and drop repeated stamps instead of raising.
        what: the word for one pose in messages.

    Raises:
        AdapterError: no poses, a NaN or infinite value, or stamps that do not increase.
    """
    xy = np.empty((t_s.shape[0], 2), dtype=np.float64)
    xy[:, 0] = x_m
    xy[:, 1] = y_m
    return _checked_trajectory(
        str(path),
        t_s,
        xy,
        yaw_rad,
        line_numbers=line_numbers,
        first_line=first_line,
        source=source,
        allow_unsorted=allow_unsorted,
        what=what,
    )


def _checked_trajectory(
    where: str,
    t_s: npt.NDArray[np.float64],
    xy: npt.NDArray[np.float64],
    yaw_rad: npt.NDArray[np.float64],
    *,
    line_numbers: npt.NDArray[np.int64] | None,
    first_line: int | None,
    source: PoseSource,
    allow_unsorted: bool,
    what: str,
    verified: bool = False,
) -> Trajectory:
    """:func:`make_trajectory` for positions already in one (N, 2) array, which is kept.
    ``verified``: the caller made sure that every value is finite and the stamps increase
    strictly, so neither is checked again."""

    def loc(i: int) -> str:
        if line_numbers is not None:
            return f"{where}:{int(line_numbers[i])}"
        if first_line is not None:
            return f"{where}:{first_line + i}"
        return f"{where}: {what} {i + 1}"

    if t_s.shape[0] == 0:
        raise AdapterError(f"{where}: holds no poses; the file must have at least one {what}")
    if not verified:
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


# --------------------------------------------------------------------------- TUM


def read_tum(
    path: str | Path, *, source: PoseSource = "ground_truth", allow_unsorted: bool = False
) -> Trajectory:
    """Read a TUM RGB-D trajectory file: one pose a line, ``timestamp tx ty tz qx qy qz qw``
    (seconds, metres, unit quaternion), fields separated by blanks, ``#`` starts a comment.

    Raises:
        AdapterError: a missing file, a line without 8 numbers, a field that is not a number,
            NaN poses, stamps that do not increase, or a file without poses.
    """
    p = Path(path)
    buf = _read_table(p, "TUM trajectory")
    if len(buf) >= _scan.ARROW_AFTER_BYTES:
        traj = _read_tum_batches(p, buf, source, allow_unsorted)
        if traj is not None:
            return traj
    result = scan_numbers(buf, start=0, ncols=8, arrow=False)
    _finish_scan(p, result, buf, _TUM_RULE)
    if result.values.shape[0] == 0:
        raise AdapterError(f"{p}: holds no poses; {_TUM_RULE}, one line per pose")
    # One contiguous array per field: the element-wise work below is then several times
    # faster than on the strided columns of the row-major table.
    v = np.ascontiguousarray(result.values.T)
    qx, qy, qz, qw = v[4], v[5], v[6], v[7]
    zero_q = (qx == 0) & (qy == 0) & (qz == 0) & (qw == 0)
    if bool(zero_q.any()):
        i = int(np.argmax(zero_q))
        raise AdapterError(
            f"{p}:{int(result.line_numbers[i])}: the quaternion qx qy qz qw is all zeros; "
            "write a unit quaternion (0 0 0 1 for no rotation)"
        )
    quaternion = (qx, qy, qz, qw)
    return _quaternion_trajectory(p, v[0], v[1:4].T, quaternion, result, source, allow_unsorted)


class _TumPart:
    """What one part of a TUM file reduces to, besides the rows it writes (see
    :func:`_reduce_tum_rows`)."""

    def __init__(self) -> None:
        self.rows = 0
        self.zero_row = -1  # the first row whose quaternion is all zeros, or -1
        self.z_lo: list[float] = []
        self.z_hi: list[float] = []
        self.cos_min: list[float] = []  # per batch, the smallest cosine of the tilt (no NaN)
        # Every yaw finite and every stamp after the one before (within the part): the
        # trajectory's checks are then done.
        self.verified = True
        self.error: BaseException | None = None


def _reduce_tum_rows(
    buf: Buffer,
    lo: int,
    hi: int,
    row0: int,
    t: npt.NDArray[np.float64],
    xy: npt.NDArray[np.float64],
    yaw: npt.NDArray[np.float64],
    part: _TumPart,
) -> None:
    """Parse the lines of ``buf[lo:hi]`` and write their stamps, positions and yaws from row
    ``row0`` on; the rest goes into ``part`` (an exception too: this runs in a thread)."""
    rows = row0
    try:
        for ts, x, y, z, qx, qy, qz, qw in _scan.arrow_batches(buf, lo, 8, False, hi):
            end = rows + ts.shape[0]
            t[rows:end] = ts
            xy[rows:end, 0] = x
            xy[rows:end, 1] = y
            sx, sy, sz, sw = qx * qx, qy * qy, qz * qz, qw * qw
            n2 = sx + sy + sz + sw
            if part.zero_row < 0 and not bool(n2.all()):  # n2 is also 0 for tiny quaternions
                zero = (qx == 0) & (qy == 0) & (qz == 0) & (qw == 0)
                if bool(zero.any()):
                    part.zero_row = rows + int(np.argmax(zero))
            np.arctan2(2.0 * (qw * qz + qx * qy), sw + sx - sy - sz, out=yaw[rows:end])
            if part.verified:
                part.verified = (
                    (rows == row0 or t[rows - 1] < ts[0])
                    and bool((ts[1:] > ts[:-1]).all())
                    and bool(np.isfinite(yaw[rows:end]).all())
                )
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = 2.0 * (sx + sy) / n2
            # min(1 - r) is 1 - max(r): rounding keeps the order of the values.
            part.cos_min.append(1.0 - float(np.fmax.reduce(ratio)))
            part.z_lo.append(float(z.min()))
            part.z_hi.append(float(z.max()))
            rows = end
    except BaseException as exc:  # handed to the caller's thread, which raises it
        part.error = exc
    part.rows = rows - row0


def _read_tum_batches(
    p: Path, buf: Buffer, source: PoseSource, allow_unsorted: bool
) -> Trajectory | None:
    """:func:`read_tum` of a large regular file through pyarrow's reader
    (:func:`mrscore.adapters._scan.arrow_batches`), each batch of rows reduced to the
    trajectory's arrays while it is in the cache, so that no table of all the numbers is
    made; None when the file is not regular (it is then read as any other). The same
    checks, messages, warnings and numbers as the other path: the expressions are those of
    :func:`quaternion_yaw` and :func:`_quaternion_tilt_cos`, term by term.

    With more than one CPU to run on, a file of :data:`TWO_THREADS_AFTER_BYTES` or more is
    read in two halves at once (cut at a line): a second thread reads the first half while
    this one counts its lines, then reads the second half, whose rows go after them.
    """
    pos = _scan.data_start(buf, 0)
    n = len(buf)
    cap = _scan.row_capacity(buf, pos, 8)
    t = np.empty(cap, dtype=np.float64)
    xy = np.empty((cap, 2), dtype=np.float64)
    yaw = np.empty(cap, dtype=np.float64)
    cut = -1
    if n - pos >= TWO_THREADS_AFTER_BYTES and _cpus() > 1:
        cut = buf.find(b"\n", pos + (n - pos) // 2) + 1
    if 0 < cut < n:
        import threading

        parts = [_TumPart(), _TumPart()]
        first = threading.Thread(
            target=_reduce_tum_rows, args=(buf, pos, cut, 0, t, xy, yaw, parts[0])
        )
        first.start()
        try:
            first_rows = _scan.count_lines(buf, pos, cut)
            _reduce_tum_rows(buf, cut, n, first_rows, t, xy, yaw, parts[1])
        finally:
            first.join()
        if parts[0].error is None and parts[0].rows != first_rows:
            return None  # cannot happen for a regular file: every line is a row
    else:
        parts = [_TumPart()]
        _reduce_tum_rows(buf, pos, n, 0, t, xy, yaw, parts[0])
    for part in parts:
        if isinstance(part.error, _scan.NotRegularError):
            return None
        if part.error is not None:
            raise part.error
    rows = sum(part.rows for part in parts)
    if rows == 0:
        return None
    first_line = _scan.first_line_of(buf, pos)
    zero_rows = [part.zero_row for part in parts if part.zero_row >= 0]
    if zero_rows:
        raise AdapterError(
            f"{p}:{first_line + min(zero_rows)}: the quaternion qx qy qz qw is all zeros; "
            "write a unit quaternion (0 0 0 1 for no rotation)"
        )
    # The arrow path gives finite stamps and positions only; the yaws and the order of the
    # stamps were checked batch by batch, and here where the halves meet.
    starts = np.cumsum([0] + [part.rows for part in parts[:-1]])[1:]
    verified = all(part.verified for part in parts) and all(
        bool(t[i - 1] < t[i]) for i in starts.tolist()
    )
    traj = _checked_trajectory(
        str(p),
        t[:rows],
        xy[:rows],
        yaw[:rows],
        line_numbers=None,
        first_line=first_line,
        source=source,
        allow_unsorted=allow_unsorted,
        what="pose",
        verified=verified,
    )
    z_range = np.array([min(min(q.z_lo) for q in parts), max(max(q.z_hi) for q in parts)])
    cos_min = np.array([c for part in parts for c in part.cos_min])
    _planarity_warning(p, z_range, cos_min, stacklevel=4)
    return traj


def _cpus() -> int:
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def write_tum(traj: Trajectory, path: str | Path) -> None:
    """Write ``traj`` as a TUM file (z = 0, quaternion of the yaw about z), with the shortest
    digits that :func:`read_tum` reads back to the same numbers."""
    n = len(traj)
    half = traj.yaw_rad / 2.0
    table = np.zeros((n, 8), dtype=np.float64)
    table[:, 0] = traj.t_s
    table[:, 1:3] = traj.xy_m
    table[:, 6] = np.sin(half)
    table[:, 7] = np.cos(half)
    _write_rows(Path(path), "# timestamp tx ty tz qx qy qz qw\n", table, " ")


def _write_rows(path: Path, header: str, table: npt.NDArray[np.float64], sep: str) -> None:
    # repr gives the shortest text that reads back to the same double.
    with path.open("w", encoding="ascii") as fh:
        fh.write(header)
        for row in table.tolist():
            fh.write(sep.join(map(repr, row)) + "\n")


# --------------------------------------------------------------------------- KITTI


def read_kitti(
    path: str | Path,
    *,
    rate_hz: float | None = None,
    timestamps: str | Path | npt.ArrayLike | None = None,
    source: PoseSource = "ground_truth",
) -> Trajectory:
    """Read a KITTI odometry pose file: one 3x4 matrix [R | t] a line, 12 numbers row by row.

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
    buf = _read_table(p, "KITTI pose")
    result = scan_numbers(buf, start=0, ncols=12)
    _finish_scan(p, result, buf, _KITTI_RULE)
    v = result.values
    if v.shape[0] == 0:
        raise AdapterError(f"{p}: holds no poses; {_KITTI_RULE}, one line per pose")
    n = v.shape[0]
    if rate_hz is not None:
        t = np.arange(n, dtype=np.float64) / rate_hz
    elif isinstance(timestamps, str | Path):
        tp = Path(timestamps)
        tbuf = _read_table(tp, "KITTI times")
        tres = scan_numbers(tbuf, start=0, ncols=1)
        _finish_scan(tp, tres, tbuf, "a times file has one number (seconds) a line")
        t = tres.values[:, 0]
    else:
        t = np.asarray(timestamps, dtype=np.float64).reshape(-1)
    if t.shape[0] != n:
        raise AdapterError(
            f"{p}: {n} poses but {t.shape[0]} time stamps; give one time stamp per pose"
        )
    # R = v[:, [0,1,2],[4,5,6],[8,9,10]], t = v[:, 3], v[:, 7], v[:, 11]
    yaw = np.arctan2(v[:, 4], v[:, 0])
    traj = make_trajectory(
        p,
        t,
        v[:, 3],
        v[:, 7],
        yaw,
        line_numbers=result.lines,
        first_line=result.first_line,
        source=source,
    )
    _planarity_warning(p, v[:, 11], v[:, 10])
    return traj


# --------------------------------------------------------------------------- EuRoC


def read_euroc(
    path: str | Path, *, source: PoseSource = "ground_truth", allow_unsorted: bool = False
) -> Trajectory:
    """Read an EuRoC MAV ground-truth CSV (``state_groundtruth_estimate0/data.csv``):
    ``#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [],
    q_RS_y [], q_RS_z [], ...`` (velocities and biases after that are ignored).

    Raises:
        AdapterError: a line without the leading 8 numbers, or invalid poses.
    """
    p = Path(path)
    buf = _read_table(p, "EuRoC ground-truth")
    first = _first_data_line(buf, skip_comments=True)
    if first is None:
        raise AdapterError(f"{p}: holds no poses; {_EUROC_RULE}")
    ncols = len([f for f in re.split(rb"[,\s]+", first[1].strip()) if f])
    if ncols < 8:
        raise AdapterError(f"{p}:{first[0]}: {_EUROC_RULE}, found {ncols}")
    result = scan_numbers(buf, start=0, ncols=ncols, comma=True)
    _finish_scan(p, result, buf, _EUROC_RULE.replace("at least 8", f"{ncols}"))
    v = result.values
    qw, qx, qy, qz = v[:, 4], v[:, 5], v[:, 6], v[:, 7]
    return _quaternion_trajectory(
        p, v[:, 0] * 1e-9, v[:, 1:4], (qx, qy, qz, qw), result, source, allow_unsorted
    )


# --------------------------------------------------------------------------- CSV


def _first_data_line(buf: Buffer, *, skip_comments: bool = False) -> tuple[int, bytes] | None:
    """(1-based line number, content) of the first non-blank line (and not a comment, when
    ``skip_comments``) among the first 64 lines."""
    pos = 0
    n = len(buf)
    for number in range(1, 65):
        if pos > n:
            break
        end = buf.find(b"\n", pos)
        end = n if end < 0 else end
        line = buf[pos:end]
        stripped = line.strip()
        if stripped and not (skip_comments and stripped.startswith(b"#")):
            return number, line
        pos = end + 1
    return None


def _normalise_name(name: str) -> str:
    name = name.strip().lstrip("#").strip().lower()
    name = re.sub(r"\[.*?\]", "", name).strip()
    return name


def _is_number(token: bytes) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _resolve_columns(
    path: Path,
    header: list[str] | None,
    ncols: int,
    columns: Mapping[str, str | int] | None,
) -> dict[str, int]:
    """Map each role (t, x, y, yaw or qx..qw) to a column index."""
    out: dict[str, int] = {}
    names = [_normalise_name(h) for h in header] if header is not None else None
    if columns is not None:
        for role, ref in columns.items():
            if role not in _ROLES:
                raise AdapterError(
                    problem_columns(path, role, f"is not a column role; use one of {_ROLES}")
                )
            if isinstance(ref, int):
                if not 0 <= ref < ncols:
                    raise AdapterError(
                        problem_columns(
                            path, role, f"column {ref} does not exist; the file has {ncols}"
                        )
                    )
                out[role] = ref
            else:
                if names is None:
                    raise AdapterError(
                        problem_columns(
                            path,
                            role,
                            f"names column {ref!r} but the file has no header line; "
                            "give 0-based column numbers instead",
                        )
                    )
                key = _normalise_name(ref)
                if key not in names:
                    raise AdapterError(
                        problem_columns(path, role, f"column {ref!r} is not in the header {header}")
                    )
                out[role] = names.index(key)
    elif names is not None:
        for role in _ROLES:
            for alias in COLUMN_ALIASES[role]:
                if alias in names:
                    out[role] = names.index(alias)
                    break
    elif ncols == 4:
        out = {"t": 0, "x": 1, "y": 2, "yaw": 3}
    elif ncols == 8:
        out = {"t": 0, "x": 1, "y": 2, "qx": 4, "qy": 5, "qz": 6, "qw": 7}
    missing = [r for r in ("t", "x", "y") if r not in out]
    has_yaw = "yaw" in out or all(q in out for q in ("qx", "qy", "qz", "qw"))
    if missing or not has_yaw:
        need = ", ".join(missing + ([] if has_yaw else ["yaw (or qx, qy, qz, qw)"]))
        found = f"the header {header}" if header is not None else f"{ncols} unnamed columns"
        raise AdapterError(
            f"{path}: columns: cannot find {need} in {found}; name the columns "
            "(e.g. columns={'t': 'time', 'x': 'x', 'y': 'y', 'yaw': 'theta'})"
        )
    return out


def problem_columns(path: Path, role: str, what: str) -> str:
    """The one-line message for a bad ``columns`` entry."""
    return f"{path}: columns.{role}: {what}"


def _roles_to_trajectory(
    path: Path,
    get: Mapping[str, npt.NDArray[np.float64]],
    *,
    time_unit: TimeUnit,
    line_numbers: npt.NDArray[np.int64] | None,
    source: PoseSource,
    allow_unsorted: bool,
    what: str,
    first_line: int | None = None,
) -> Trajectory:
    if time_unit not in _TIME_SCALE:
        raise AdapterError(f"{path}: time_unit = {time_unit!r}: use one of s, ms, us, ns")
    t = get["t"] * _TIME_SCALE[time_unit]
    yaw = get["yaw"] if "yaw" in get else quaternion_yaw(get["qx"], get["qy"], get["qz"], get["qw"])
    return make_trajectory(
        path,
        t,
        get["x"],
        get["y"],
        yaw,
        line_numbers=line_numbers,
        first_line=first_line,
        source=source,
        allow_unsorted=allow_unsorted,
        what=what,
    )


def read_csv(
    path: str | Path,
    *,
    columns: Mapping[str, str | int] | None = None,
    time_unit: TimeUnit = "s",
    source: PoseSource = "ground_truth",
    allow_unsorted: bool = False,
) -> Trajectory:
    """Read a comma- (or blank-) separated table of poses.

    A first line with a field that is not a number is the header (a leading ``#`` is
    allowed). ``columns`` maps the roles ``t``, ``x``, ``y`` and ``yaw`` (radians) — or
    ``qx``, ``qy``, ``qz``, ``qw`` instead of ``yaw`` — to header names or 0-based column
    numbers. Without it, header names are matched against :data:`COLUMN_ALIASES`; a file
    without header is read as ``t, x, y, yaw`` (4 columns) or in TUM order (8 columns).
    Quoted fields are not supported.

    Raises:
        AdapterError: roles that cannot be found, rows of another length, fields that are not
            numbers, or invalid poses.
    """
    p = Path(path)
    buf = _read_table(p, "CSV trajectory")
    first = _first_data_line(buf)
    if first is None:
        raise AdapterError(f"{p}: holds no poses; a CSV trajectory has one pose a line")
    line_no, line = first
    fields = [f for f in re.split(rb"\s*,\s*|\s+", line.strip()) if f]
    header: list[str] | None = None
    start = 0
    if line.lstrip().startswith(b"#") or not all(_is_number(f) for f in fields):
        header = [f.decode("utf-8", "replace") for f in fields]
        if header and header[0].strip() == "#":
            header = header[1:]
        # skip up to the end of the header line
        offset = 0
        for _ in range(line_no):
            nl = buf.find(b"\n", offset)
            offset = len(buf) if nl < 0 else nl + 1
        start = offset
    ncols = len(header) if header is not None else len(fields)
    roles = _resolve_columns(p, header, ncols, columns)
    rule = f"a line of this CSV file has {ncols} fields like its first line"
    result = scan_numbers(buf, start=start, ncols=ncols, comma=True)
    _finish_scan(p, result, buf, rule)
    if result.values.shape[0] == 0:
        raise AdapterError(f"{p}: holds no poses, only a header; add one pose a line")
    get = {role: result.values[:, i] for role, i in roles.items()}
    return _roles_to_trajectory(
        p,
        get,
        time_unit=time_unit,
        line_numbers=result.lines,
        first_line=result.first_line,
        source=source,
        allow_unsorted=allow_unsorted,
        what="line",
    )


# --------------------------------------------------------------------------- Parquet


def read_parquet(
    path: str | Path,
    *,
    columns: Mapping[str, str] | None = None,
    time_unit: TimeUnit = "s",
    source: PoseSource = "ground_truth",
    allow_unsorted: bool = False,
) -> Trajectory:
    """Read a Parquet table of poses; ``columns`` as in :func:`read_csv` (names only).

    Raises:
        AdapterError: not a Parquet file, roles that cannot be found, non-numeric columns or
            invalid poses.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    p = Path(path)
    if not p.is_file():
        raise AdapterError(f"{p}: no such file; give the path of an existing Parquet file")
    try:
        table = pq.read_table(p)
    except (pa.ArrowException, OSError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise AdapterError(f"{p}: is not a readable Parquet file ({first})") from None
    header = [str(n) for n in table.column_names]
    roles = _resolve_columns(p, header, len(header), columns)
    get: dict[str, npt.NDArray[np.float64]] = {}
    for role, i in roles.items():
        col = table.column(i)
        try:
            get[role] = np.asarray(col.to_numpy(zero_copy_only=False), dtype=np.float64)
        except (TypeError, ValueError, pa.ArrowException):
            raise AdapterError(
                f"{p}: column {header[i]!r} ({col.type}) holds no numbers; "
                f"columns.{role} must name a numeric column"
            ) from None
    if table.num_rows == 0:
        raise AdapterError(f"{p}: holds no poses; the table has no rows")
    return _roles_to_trajectory(
        p,
        get,
        time_unit=time_unit,
        line_numbers=None,
        source=source,
        allow_unsorted=allow_unsorted,
        what="row",
    )


def write_parquet(traj: Trajectory, path: str | Path) -> None:
    """Write ``traj`` as a Parquet table with columns ``t``, ``x``, ``y``, ``yaw``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table(
        {"t": traj.t_s, "x": traj.xy_m[:, 0], "y": traj.xy_m[:, 1], "yaw": traj.yaw_rad}
    )
    pq.write_table(table, Path(path))


def write_csv(traj: Trajectory, path: str | Path) -> None:
    """Write ``traj`` as CSV with the header ``t,x,y,yaw`` (seconds, metres, radians)."""
    table = np.column_stack([traj.t_s, traj.xy_m, traj.yaw_rad])
    _write_rows(Path(path), "t,x,y,yaw\n", table, ",")


# --------------------------------------------------------------------------- dispatch


def detect_format(path: str | Path) -> TrajectoryFormat:
    """Guess a trajectory file's format from its name and first line.

    ``.parquet`` is Parquet; ``.tum`` TUM; ``.kitti`` KITTI; a ``.csv`` whose first line
    starts with ``#timestamp`` EuRoC, any other ``.csv`` CSV; for other names, 8 blank-
    separated numbers a line is TUM and 12 KITTI.

    Raises:
        AdapterError: the format cannot be told.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in (".parquet", ".pq"):
        return "parquet"
    if suffix == ".tum":
        return "tum"
    if suffix == ".kitti":
        return "kitti"
    buf = _read_bytes(p, "trajectory", 65536)
    if suffix == ".csv":
        return "euroc" if buf.lstrip().lower().startswith(b"#timestamp") else "csv"
    for line in buf.split(b"\n")[:-1] or buf.split(b"\n"):
        stripped = line.split(b"#", 1)[0].strip()
        if not stripped:
            continue
        if b"," in stripped:
            return "csv"
        n = len(stripped.split())
        if n == 8:
            return "tum"
        if n == 12:
            return "kitti"
        break
    raise AdapterError(
        f"{p}: cannot tell the trajectory format from the name or the first line; name the "
        "format (tum, kitti, euroc, csv or parquet)"
    )


def read_trajectory(
    path: str | Path,
    format: TrajectoryFormat = "auto",
    *,
    source: PoseSource = "ground_truth",
    allow_unsorted: bool = False,
    rate_hz: float | None = None,
    columns: Mapping[str, str] | None = None,
) -> Trajectory:
    """Read a trajectory file of any supported format (``auto``: :func:`detect_format`).

    ``rate_hz`` is needed for KITTI files (no stamps); ``columns`` applies to CSV and Parquet.

    Raises:
        AdapterError: as the reader of the format does.
    """
    fmt = detect_format(path) if format == "auto" else format
    if fmt == "tum":
        return read_tum(path, source=source, allow_unsorted=allow_unsorted)
    if fmt == "kitti":
        return read_kitti(path, rate_hz=rate_hz, source=source)
    if fmt == "euroc":
        return read_euroc(path, source=source, allow_unsorted=allow_unsorted)
    if fmt == "csv":
        return read_csv(path, columns=columns, source=source, allow_unsorted=allow_unsorted)
    if fmt == "parquet":
        return read_parquet(path, columns=columns, source=source, allow_unsorted=allow_unsorted)
    raise AdapterError(
        f"{path}: format = {fmt!r}: unknown trajectory format; use auto, tum, kitti, euroc, "
        "csv or parquet"
    )
