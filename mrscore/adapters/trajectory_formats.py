"""The trajectory file formats, by name: what ``read_trajectory``, ``ingest`` and
``mrscore score --format`` read.

A format is a module with a reader and a :class:`~mrscore.adapters.poses.FileFormat` (its
reader, suffixes and sniff), and one registration in :data:`TRAJECTORY_FORMATS` (a
:class:`mrscore.registry.Registry`; third parties may also use the entry-point group
``mrscore.trajectory_formats``). The order of registration is the order in which ``auto`` asks
the formats' sniffs.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from mrscore.adapters import csv_file, euroc_file, kitti_file, parquet_file, tum_file
from mrscore.adapters._scan import read_bytes
from mrscore.adapters.poses import FileFormat, ReadOptions
from mrscore.errors import AdapterError
from mrscore.registry import Registry
from mrscore.trajectories.trajectory import PoseSource, Trajectory

#: A format name of :data:`TRAJECTORY_FORMATS`, or ``auto``.
TrajectoryFormat = str

#: Every trajectory format, by the name ``--format`` gives it.
TRAJECTORY_FORMATS: Registry[FileFormat] = Registry(
    "trajectory format", "mrscore.trajectory_formats", error=AdapterError
)
TRAJECTORY_FORMATS.register("tum", tum_file.FORMAT)
TRAJECTORY_FORMATS.register("kitti", kitti_file.FORMAT)
TRAJECTORY_FORMATS.register("euroc", euroc_file.FORMAT)
TRAJECTORY_FORMATS.register("csv", csv_file.FORMAT)
TRAJECTORY_FORMATS.register("parquet", parquet_file.FORMAT)


def format_names() -> str:
    """``auto, tum, kitti, euroc, csv or parquet``: the names a user may give."""
    names = ["auto", *TRAJECTORY_FORMATS.in_order()]
    return ", ".join(names[:-1]) + " or " + names[-1]


def detect_format(path: str | Path) -> TrajectoryFormat:
    """Guess a trajectory file's format from its name and first bytes.

    A suffix that one format claims names it (``.tum``, ``.kitti``, ``.parquet``); among
    formats that share the suffix (``.csv``: EuRoC, whose first line starts with
    ``#timestamp``, and CSV), the first whose sniff accepts the file, else the last of them.
    A file whose suffix no format claims is of the first format whose sniff accepts it: 8
    blank-separated numbers on the first line are TUM, 12 KITTI, a first line starting with
    ``#timestamp`` EuRoC, a comma CSV.

    Raises:
        AdapterError: the format cannot be told.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    order = TRAJECTORY_FORMATS.in_order()
    claims = [name for name in order if suffix in TRAJECTORY_FORMATS.get(name).suffixes]
    if len(claims) == 1:
        return claims[0]
    head = read_bytes(p, "trajectory", 65536)
    for name in claims or order:
        sniff = TRAJECTORY_FORMATS.get(name).sniff
        if sniff is not None and sniff(head):
            return name
    if claims:
        return claims[-1]
    raise AdapterError(
        f"{p}: cannot tell the trajectory format from the name or the first line; name the "
        f"format ({format_names().removeprefix('auto, ')})"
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
    """Read a trajectory file of any registered format (``auto``: :func:`detect_format`).

    ``rate_hz`` is needed for KITTI files (no stamps); ``columns`` applies to CSV and Parquet.

    Raises:
        AdapterError: as the reader of the format does, or an unknown format.
    """
    fmt = detect_format(path) if format == "auto" else format
    if fmt not in TRAJECTORY_FORMATS:
        raise AdapterError(
            f"{path}: format = {fmt!r}: unknown trajectory format; use {format_names()}"
        )
    options = ReadOptions(
        source=source, allow_unsorted=allow_unsorted, rate_hz=rate_hz, columns=columns
    )
    return TRAJECTORY_FORMATS.get(fmt).read(Path(path), options)


__all__ = [
    "TRAJECTORY_FORMATS",
    "FileFormat",
    "ReadOptions",
    "TrajectoryFormat",
    "detect_format",
    "format_names",
    "read_trajectory",
]
