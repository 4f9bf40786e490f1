"""CSV tables of poses, and the column roles CSV and Parquet tables share.

A first line with a field that is not a number is the header (a leading ``#`` is allowed).
``columns`` maps the roles ``t``, ``x``, ``y`` and ``yaw`` (radians) — or ``qx``, ``qy``,
``qz``, ``qw`` instead of ``yaw`` — to header names or 0-based column numbers. Without it,
header names are matched against :data:`COLUMN_ALIASES`; a file without header is read as
``t, x, y, yaw`` (4 columns) or in TUM order (8 columns). Quoted fields are not supported.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt

from mrscore.adapters._scan import first_data_line, read_numbers, read_table
from mrscore.adapters.poses import (
    FileFormat,
    ReadOptions,
    first_row,
    make_trajectory,
    quaternion_yaw,
    write_rows,
)
from mrscore.errors import AdapterError
from mrscore.trajectories.trajectory import PoseSource, Trajectory

TimeUnit = Literal["s", "ms", "us", "ns"]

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


def _normalise_name(name: str) -> str:
    name = name.strip().lstrip("#").strip().lower()
    return re.sub(r"\[.*?\]", "", name).strip()


def _is_number(token: bytes) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def problem_columns(path: Path, role: str, what: str) -> str:
    """The one-line message for a bad ``columns`` entry."""
    return f"{path}: columns.{role}: {what}"


def resolve_columns(
    path: Path,
    header: list[str] | None,
    ncols: int,
    columns: Mapping[str, str | int] | None,
) -> dict[str, int]:
    """Map each role (t, x, y, yaw or qx..qw) to a column index.

    Raises:
        AdapterError: a role that is not one, a column that is not there, or roles missing.
    """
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


def roles_to_trajectory(
    path: Path,
    get: Mapping[str, npt.NDArray[np.float64]],
    *,
    time_unit: TimeUnit,
    line_of: Callable[[int], int] | None,
    source: PoseSource,
    allow_unsorted: bool,
    what: str,
) -> Trajectory:
    """The trajectory of the columns found for each role (``line_of``: the line of a row,
    or None for tables without lines)."""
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
        line_of=line_of,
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
    """Read a comma- (or blank-) separated table of poses (see the module's documentation).

    Raises:
        AdapterError: roles that cannot be found, rows of another length, fields that are not
            numbers, or invalid poses.
    """
    p = Path(path)
    buf = read_table(p, "CSV trajectory")
    first = first_data_line(buf)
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
        for _ in range(line_no):  # skip up to the end of the header line
            nl = buf.find(b"\n", start)
            start = len(buf) if nl < 0 else nl + 1
    ncols = len(header) if header is not None else len(fields)
    roles = resolve_columns(p, header, ncols, columns)
    rule = f"a line of this CSV file has {ncols} fields like its first line"
    table = read_numbers(p, buf, ncols=ncols, rule=rule, start=start, comma=True)
    if table.values.shape[0] == 0:
        raise AdapterError(f"{p}: holds no poses, only a header; add one pose a line")
    return roles_to_trajectory(
        p,
        {role: table.values[:, i] for role, i in roles.items()},
        time_unit=time_unit,
        line_of=table.line_of,
        source=source,
        allow_unsorted=allow_unsorted,
        what="line",
    )


def write_csv(traj: Trajectory, path: str | Path) -> None:
    """Write ``traj`` as CSV with the header ``t,x,y,yaw`` (seconds, metres, radians)."""
    table = np.column_stack([traj.t_s, traj.xy_m, traj.yaw_rad])
    write_rows(Path(path), "t,x,y,yaw\n", table, ",")


def _read(path: Path, options: ReadOptions) -> Trajectory:
    return read_csv(
        path, columns=options.columns, source=options.source, allow_unsorted=options.allow_unsorted
    )


def _sniff(head: bytes) -> bool:
    row = first_row(head)
    return row is not None and b"," in row


FORMAT = FileFormat(read=_read, suffixes=(".csv",), sniff=_sniff)
