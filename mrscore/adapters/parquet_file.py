"""Parquet tables of poses; columns as in :mod:`mrscore.adapters.csv_file` (names only)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import numpy.typing as npt

from mrscore.adapters.csv_file import TimeUnit, resolve_columns, roles_to_trajectory
from mrscore.adapters.poses import FileFormat, ReadOptions
from mrscore.errors import AdapterError
from mrscore.trajectories.trajectory import PoseSource, Trajectory


def read_parquet(
    path: str | Path,
    *,
    columns: Mapping[str, str] | None = None,
    time_unit: TimeUnit = "s",
    source: PoseSource = "ground_truth",
    allow_unsorted: bool = False,
) -> Trajectory:
    """Read a Parquet table of poses.

    Raises:
        AdapterError: not a Parquet file, roles that cannot be found, non-numeric columns or
            invalid poses.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    from mrscore import _arrow

    p = Path(path)
    if not p.is_file():
        raise AdapterError(f"{p}: no such file; give the path of an existing Parquet file")
    try:
        table = pq.read_table(p)
    except (pa.ArrowException, OSError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise AdapterError(f"{p}: is not a readable Parquet file ({first})") from None
    header = [str(n) for n in table.column_names]
    roles = resolve_columns(p, header, len(header), columns)
    get: dict[str, npt.NDArray[np.float64]] = {}
    for role, i in roles.items():
        col = table.column(i)
        try:
            get[role] = np.asarray(_arrow.to_numpy(col), dtype=np.float64)
        except (TypeError, ValueError, pa.ArrowException):
            raise AdapterError(
                f"{p}: column {header[i]!r} ({col.type}) holds no numbers; "
                f"columns.{role} must name a numeric column"
            ) from None
    if table.num_rows == 0:
        raise AdapterError(f"{p}: holds no poses; the table has no rows")
    return roles_to_trajectory(
        p,
        get,
        time_unit=time_unit,
        line_of=None,
        source=source,
        allow_unsorted=allow_unsorted,
        what="row",
    )


def write_parquet(traj: Trajectory, path: str | Path) -> None:
    """Write ``traj`` as a Parquet table with columns ``t``, ``x``, ``y``, ``yaw``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from mrscore import _arrow

    columns = {"t": traj.t_s, "x": traj.xy_m[:, 0], "y": traj.xy_m[:, 1], "yaw": traj.yaw_rad}
    schema = pa.schema([(name, pa.float64()) for name in columns])
    pq.write_table(_arrow.table(columns, schema), Path(path))


def _read(path: Path, options: ReadOptions) -> Trajectory:
    return read_parquet(
        path, columns=options.columns, source=options.source, allow_unsorted=options.allow_unsorted
    )


FORMAT = FileFormat(read=_read, suffixes=(".parquet", ".pq"))
