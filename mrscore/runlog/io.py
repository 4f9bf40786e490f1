"""RunLog on disk: a directory of four files, written atomically, read lazily.

Layout 3, written (see ``spec/v1/runlog.md``)::

    runlog.json            RunMeta (kind "runlog", spec_version 1, layout_version 3)
    trajectories.parquet   long form: robot, source, t_s, x_mm, y_mm, yaw_urad (positions and
                           headings as whole millimetres and microradians, delta-encoded),
                           x_rest_m, y_rest_m, yaw_rest_rad (what the steps leave over: the
                           poses read back bit for bit); a robot whose estimate is its ground
                           truth stored once (ground_truth+estimate)
    maps.parquet           one row per snapshot: t_s, robot, resolution_m, origin_x_m,
                           origin_y_m, origin_yaw_rad, rows, cols, encoding, data,
                           first_known_times, first_known (raw rasters, the file compressed)
    events.jsonl.zst       one JSON object per line (t_s, kind, robot, data), zstd-compressed

Layout 2, read and written on request: the same, with the poses as float64 metres and radians
(x_m, y_m, yaw_rad). Layout 1, read and written on request: as layout 2 with ``events.jsonl``
plain and every raster compressed alone (``encoding`` ``zstd``), first-known times as a
float32 raster.

A RunLog is written into a hidden sibling directory, every file fsynced, then renamed into
place, so a reader sees either no RunLog or a complete one. Maps are read on demand: reading
a RunLog loads the snapshot index, and each raster is decompressed when asked for.

One module over 500 lines on purpose: the one writer and the one reader of one on-disk format,
sharing its file names, schemas and codec, kept together so that they cannot drift.
"""

from __future__ import annotations

import json
import math
import shutil
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
import numpy.typing as npt
import pyarrow as pa
import pyarrow.parquet as pq

from mrscore import _arrow
from mrscore._atomic import fsync_dir, fsync_file, replace_directory, temporary_dir
from mrscore.errors import MrscoreError, SpecError, problem
from mrscore.maps.grid import OccupancyGrid
from mrscore.runlog.model import MapSnapshot, RunEvent, RunLog
from mrscore.runlog.rasters import (
    decode_first_known,
    encode_first_known,
    time_table,
)
from mrscore.spec.runlog import RUNLOG_LAYOUT, RunLogLayout, RunMeta
from mrscore.trajectories.trajectory import (
    POSITION_STEPS_PER_M,
    YAW_STEPS_PER_RAD,
    PoseSource,
    Trajectory,
    join_steps,
    split_steps,
)

META_FILE = "runlog.json"
TRAJECTORIES_FILE = "trajectories.parquet"
MAPS_FILE = "maps.parquet"
EVENTS_FILE = "events.jsonl"
#: Layout 2's events: the JSON lines of layout 1, zstd-compressed.
EVENTS_FILE_ZST = "events.jsonl.zst"
#: The files of a RunLog, by layout.
LAYOUT_FILES: dict[int, tuple[str, ...]] = {
    1: (META_FILE, TRAJECTORIES_FILE, MAPS_FILE, EVENTS_FILE),
    2: (META_FILE, TRAJECTORIES_FILE, MAPS_FILE, EVENTS_FILE_ZST),
    3: (META_FILE, TRAJECTORIES_FILE, MAPS_FILE, EVENTS_FILE_ZST),
}
#: The layout of ``maps.parquet`` in each RunLog layout (layout 3 changed only the poses).
MAPS_LAYOUT: dict[int, int] = {1: 1, 2: 2, 3: 2}
FILES = LAYOUT_FILES[RUNLOG_LAYOUT]

#: Raster codec of layout 1's maps.parquet (data and first_known columns, each compressed).
MAP_ENCODING = "zstd"
#: Raster codec of layout 2: the raster's bytes as they are; the Parquet file is compressed.
RAW_ENCODING = "raw"
#: The pose source of layouts 2 and 3 for a robot whose estimate is its ground truth, stored once.
BOTH_SOURCES = "ground_truth+estimate"
#: zstd level of layout 2's files: close to the best ratio at a few ms per 100 kB.
ZSTD_LEVEL = 9

TRAJECTORY_SCHEMA = pa.schema(
    [
        ("robot", pa.string()),
        ("source", pa.string()),
        ("t_s", pa.float64()),
        ("x_m", pa.float64()),
        ("y_m", pa.float64()),
        ("yaw_rad", pa.float64()),
    ]
)

#: Layout 3's columns of a pose value: its steps, its rest, the value's name, steps per unit.
_STEP_COLUMNS = (
    ("x_mm", "x_rest_m", "x_m", POSITION_STEPS_PER_M),
    ("y_mm", "y_rest_m", "y_m", POSITION_STEPS_PER_M),
    ("yaw_urad", "yaw_rest_rad", "yaw_rad", YAW_STEPS_PER_RAD),
)
#: Layout 3's poses: layout 2's names and times, then each pose value as whole millimetres or
#: microradians (``trajectories.POSITION_STEPS_PER_M``, ``YAW_STEPS_PER_RAD``) and what each
#: step leaves over (0 for a pose at that precision, as the simulator records them).
TRAJECTORY_SCHEMA_V3 = pa.schema(
    [
        *(f for f in TRAJECTORY_SCHEMA if f.name in ("robot", "source", "t_s")),
        *((steps, pa.int64()) for steps, _, _, _ in _STEP_COLUMNS),
        *((rest, pa.float64()) for _, rest, _, _ in _STEP_COLUMNS),
    ]
)

MAP_SCHEMA = pa.schema(
    [
        ("t_s", pa.float64()),
        ("robot", pa.string()),
        ("resolution_m", pa.float64()),
        ("origin_x_m", pa.float64()),
        ("origin_y_m", pa.float64()),
        ("origin_yaw_rad", pa.float64()),
        ("rows", pa.int32()),
        ("cols", pa.int32()),
        ("encoding", pa.string()),
        ("data", pa.large_binary()),
        ("first_known", pa.large_binary()),
    ]
)
MAP_SCHEMA_V2 = pa.schema(
    [
        *(f for f in MAP_SCHEMA if f.name != "first_known"),
        ("first_known_times", pa.list_(pa.float32())),
        ("first_known", pa.large_binary()),
    ]
)
_RASTER_COLUMNS = ("data", "first_known", "first_known_times")
_MAP_INDEX_COLUMNS = [f.name for f in MAP_SCHEMA if f.name not in _RASTER_COLUMNS]
_POSE_SOURCES: tuple[PoseSource, ...] = ("ground_truth", "estimate")

# Buffers are flushed as Parquet row groups when they reach these sizes, which bounds the
# memory of a long run and the amount read for one lazily loaded snapshot.
_POSE_ROWS_PER_GROUP = 1 << 16
_MAP_BYTES_PER_GROUP = 32 << 20
_MAP_ROWS_PER_GROUP = 64
# Layout 2 buffers raw rasters (the file compresses them together): at most this many bytes.
_RAW_MAP_BYTES_PER_GROUP = 64 << 20


def _compress(raw: bytes) -> bytes:
    return bytes(pa.compress(raw, codec=MAP_ENCODING, asbytes=True))


def _decompress(blob: pa.Buffer, size: int, encoding: str, where: str) -> pa.Buffer:
    if encoding != MAP_ENCODING:
        raise SpecError(
            problem(where, "encoding", encoding, "unknown raster encoding", f"use {MAP_ENCODING!r}")
        )
    try:
        out: pa.Buffer = pa.decompress(blob, decompressed_size=size, codec=encoding)
    except (OSError, ValueError, pa.ArrowException):
        msg = problem(
            where, "data", None, "the raster cannot be decompressed", "rewrite the RunLog"
        )
        raise SpecError(msg) from None
    return out


class RunLogWriter:
    """Writes a RunLog incrementally and atomically; use as a context manager.

    Poses, snapshots and events are appended while the run goes on and flushed in bounded
    chunks; leaving the ``with`` block normally publishes the RunLog under ``directory``,
    leaving it with an exception discards everything written. ``layout`` is the folder layout
    to write (default the current one, :data:`~mrscore.spec.runlog.RUNLOG_LAYOUT`; 1 writes
    the first layout, which every reader of RunLogs reads).

    Example::

        with RunLogWriter(out_dir, meta) as w:
            w.add_pose("robot_0", "ground_truth", t, x, y, yaw)
            w.add_snapshot(snapshot)
            w.set_meta(final_meta)

    Raises:
        MrscoreError: ``directory`` already holds something and ``overwrite`` is False.
    """

    def __init__(
        self,
        directory: Path,
        meta: RunMeta,
        *,
        overwrite: bool = False,
        layout: RunLogLayout = RUNLOG_LAYOUT,
    ) -> None:
        self.directory = Path(directory)
        self.meta = meta
        self.overwrite = overwrite
        self.layout: RunLogLayout = layout
        if self.directory.exists() and not overwrite:
            raise MrscoreError(
                problem(
                    self.directory,
                    None,
                    None,
                    "already exists",
                    "choose a new directory or pass overwrite=True",
                )
            )
        self.directory.parent.mkdir(parents=True, exist_ok=True)
        self._tmp = temporary_dir(self.directory.parent, prefix=f".{self.directory.name}.")
        try:
            self._open_files()
        except BaseException:
            shutil.rmtree(self._tmp, ignore_errors=True)
            raise
        self._done = False

    def _open_files(self) -> None:
        self._poses: dict[str, list[Any]] = {f.name: [] for f in TRAJECTORY_SCHEMA}
        self._pose_tables: list[pa.Table] = []
        self._pose_table_rows = 0
        self._maps: dict[str, list[Any]] = {f.name: [] for f in MAP_SCHEMA}
        self._raw_snaps: list[MapSnapshot] = []
        self._map_bytes = 0
        if self.layout == 1:
            self._traj_writer: pq.ParquetWriter | None = pq.ParquetWriter(
                self._tmp / TRAJECTORIES_FILE, TRAJECTORY_SCHEMA, compression="zstd"
            )
            # The rasters are compressed already; dictionary encoding and statistics of
            # megabyte-sized blobs would cost seconds for nothing.
            self._map_writer: pq.ParquetWriter | None = pq.ParquetWriter(
                self._tmp / MAPS_FILE,
                MAP_SCHEMA,
                compression="none",
                use_dictionary=False,
                write_statistics=False,
            )
            self._events: Any = (self._tmp / EVENTS_FILE).open("w", encoding="utf-8")
            return
        encoding: dict[str, Any]
        if self.layout == 2:
            # Layout 2: floats split into byte streams (their exponents compress).
            schema = TRAJECTORY_SCHEMA
            encoding = {"use_byte_stream_split": ["t_s", "x_m", "y_m", "yaw_rad"]}
        else:
            # Layout 3: poses as whole steps, each stored as its difference from the one
            # before (a robot moves a few centimetres a sample: a byte or two a value).
            schema = TRAJECTORY_SCHEMA_V3
            encoding = {
                "column_encoding": {
                    "t_s": "BYTE_STREAM_SPLIT",
                    **{steps: "DELTA_BINARY_PACKED" for steps, _, _, _ in _STEP_COLUMNS},
                    **{rest: "BYTE_STREAM_SPLIT" for _, rest, _, _ in _STEP_COLUMNS},
                }
            }
        # Names as dictionaries, everything zstd-compressed.
        self._traj_writer = pq.ParquetWriter(
            self._tmp / TRAJECTORIES_FILE,
            schema,
            compression="zstd",
            compression_level=ZSTD_LEVEL,
            use_dictionary=["robot", "source"],
            **encoding,
        )
        # Raw rasters in pages as large as a row group: the compressor sees the rasters of
        # a group together and stores once what the robots' maps share.
        self._map_writer = pq.ParquetWriter(
            self._tmp / MAPS_FILE,
            MAP_SCHEMA_V2,
            compression="zstd",
            compression_level=ZSTD_LEVEL,
            use_dictionary=["robot", "encoding"],
            write_statistics=False,
            data_page_size=_RAW_MAP_BYTES_PER_GROUP,
        )
        self._events = pa.CompressedOutputStream(
            pa.OSFile(str(self._tmp / EVENTS_FILE_ZST), "wb"), "zstd"
        )

    # ------------------------------------------------------------------ appending

    def add_pose(
        self, robot: str, source: PoseSource, t_s: float, x_m: float, y_m: float, yaw_rad: float
    ) -> None:
        """Append one pose of ``robot`` from ``source`` (poses of a robot in time order)."""
        p = self._poses
        p["robot"].append(robot)
        p["source"].append(source)
        p["t_s"].append(float(t_s))
        p["x_m"].append(float(x_m))
        p["y_m"].append(float(y_m))
        p["yaw_rad"].append(float(yaw_rad))
        if len(p["t_s"]) >= _POSE_ROWS_PER_GROUP:
            self._flush_poses()

    def add_trajectory(
        self, robot: str, trajectory: Trajectory, source: PoseSource | None = None
    ) -> None:
        """Append a whole trajectory of ``robot``; ``source`` defaults to
        ``trajectory.source``."""
        self._add_trajectory(robot, trajectory, trajectory.source if source is None else source)

    def _add_trajectory(self, robot: str, trajectory: Trajectory, source: str) -> None:
        self._flush_poses()
        n = len(trajectory)
        table = _arrow.table(
            {
                "robot": _arrow.repeat(robot, n),
                "source": _arrow.repeat(source, n),
                "t_s": trajectory.t_s.astype(np.float64),
                "x_m": trajectory.xy_m[:, 0].astype(np.float64),
                "y_m": trajectory.xy_m[:, 1].astype(np.float64),
                "yaw_rad": trajectory.yaw_rad.astype(np.float64),
            },
            schema=TRAJECTORY_SCHEMA,
        )
        if self.layout == 1:
            self._writer("traj").write_table(table, row_group_size=_POSE_ROWS_PER_GROUP)
            return
        # Trajectories are short next to a row group: gather them, so that the file is a few
        # large column chunks rather than many small ones.
        self._pose_tables.append(table)
        self._pose_table_rows += n
        if self._pose_table_rows >= _POSE_ROWS_PER_GROUP:
            self._flush_pose_tables()

    def add_snapshot(self, snap: MapSnapshot) -> None:
        """Append one map snapshot (layout 1 compresses its rasters now, layout 2 when the
        snapshots of a row group are written together)."""
        g = snap.grid
        data = np.ascontiguousarray(g.data, dtype=np.int8)
        if snap.first_known_s is not None and snap.first_known_s.shape != data.shape:
            msg = (
                f"first_known_s of {snap.robot!r} at t = {snap.t_s} has shape "
                f"{snap.first_known_s.shape}, the grid {data.shape}"
            )
            raise ValueError(msg)
        if self.layout >= 2:
            self._raw_snaps.append(snap)
            self._map_bytes += data.nbytes * (5 if snap.first_known_s is not None else 1)
            if (
                len(self._raw_snaps) >= _MAP_ROWS_PER_GROUP
                or self._map_bytes >= _RAW_MAP_BYTES_PER_GROUP
            ):
                self._flush_maps()
            return
        fk: bytes | None = None
        if snap.first_known_s is not None:
            fk = _compress(np.ascontiguousarray(snap.first_known_s, dtype="<f4").tobytes())
        blob = _compress(data.tobytes())
        m = self._maps
        _append_index(m, snap)
        m["encoding"].append(MAP_ENCODING)
        m["data"].append(blob)
        m["first_known"].append(fk)
        self._map_bytes += len(blob) + (len(fk) if fk else 0)
        if len(m["t_s"]) >= _MAP_ROWS_PER_GROUP or self._map_bytes >= _MAP_BYTES_PER_GROUP:
            self._flush_maps()

    def add_event(self, event: RunEvent) -> None:
        """Append one event."""
        line = {
            "t_s": float(event.t_s),
            "kind": event.kind,
            "robot": event.robot,
            "data": event.data,
        }
        text = json.dumps(line, allow_nan=False, sort_keys=True) + "\n"
        if self.layout == 1:
            self._events.write(text)
        else:
            self._events.write(text.encode("utf-8"))

    def set_meta(self, meta: RunMeta) -> None:
        """Replace the metadata written at the end (e.g. with the final status and end time)."""
        self.meta = meta

    # ------------------------------------------------------------------ finishing

    def _writer(self, which: str) -> pq.ParquetWriter:
        w = self._traj_writer if which == "traj" else self._map_writer
        if w is None:
            msg = "the RunLog writer is already closed"
            raise RuntimeError(msg)
        return w

    def _flush_poses(self) -> None:
        if self._poses["t_s"]:
            table = _arrow.table(self._poses, TRAJECTORY_SCHEMA)
            self._poses = {f.name: [] for f in TRAJECTORY_SCHEMA}
            if self.layout == 1:
                self._writer("traj").write_table(table)
            else:
                self._pose_tables.append(table)
                self._pose_table_rows += table.num_rows
                if self._pose_table_rows >= _POSE_ROWS_PER_GROUP:
                    self._flush_pose_tables()

    def _flush_pose_tables(self) -> None:
        if self._pose_tables:
            table = pa.concat_tables(self._pose_tables)
            self._pose_tables, self._pose_table_rows = [], 0
            if self.layout == 3:
                table = _in_steps(table)
            self._writer("traj").write_table(table, row_group_size=table.num_rows)

    def _flush_maps(self) -> None:
        if self.layout >= 2:
            self._flush_raw_maps()
            return
        if self._maps["t_s"]:
            table = _arrow.table(self._maps, MAP_SCHEMA)
            self._writer("maps").write_table(table)
            self._maps = {f.name: [] for f in MAP_SCHEMA}
            self._map_bytes = 0

    def _flush_raw_maps(self) -> None:
        snaps, self._raw_snaps, self._map_bytes = self._raw_snaps, [], 0
        if not snaps:
            return
        # One time table for the group: a time has the same index in every raster.
        table = time_table([s.first_known_s for s in snaps if s.first_known_s is not None])
        times = table.view(np.float32)
        m: dict[str, list[Any]] = {f.name: [] for f in MAP_SCHEMA_V2}
        for snap in snaps:
            _append_index(m, snap)
            m["encoding"].append(RAW_ENCODING)
            m["data"].append(np.ascontiguousarray(snap.grid.data, dtype=np.int8).tobytes())
            if snap.first_known_s is None:
                m["first_known_times"].append(None)
                m["first_known"].append(None)
            else:
                m["first_known_times"].append(times)
                m["first_known"].append(encode_first_known(snap.first_known_s, table))
        self._writer("maps").write_table(_arrow.table(m, MAP_SCHEMA_V2), row_group_size=len(snaps))

    def _close_files(self) -> None:
        for w in (self._traj_writer, self._map_writer):
            if w is not None:
                w.close()
        self._traj_writer = self._map_writer = None
        if not self._events.closed:
            self._events.close()

    def close(self) -> Path:
        """Finish: flush, write ``runlog.json``, fsync and rename into place. Returns the
        RunLog directory."""
        if self._done:
            return self.directory
        try:
            self._finish_files()
        except BaseException:
            # Whatever failed at the end (a pose that cannot be stored, a full disk): nothing
            # is published and nothing is left behind.
            self.abort()
            raise
        # At every instant the name points at a complete RunLog or at nothing.
        replace_directory(self._tmp, self.directory)
        self._done = True
        return self.directory

    def _finish_files(self) -> None:
        self._flush_poses()
        self._flush_pose_tables()
        self._flush_maps()
        self._close_files()
        meta = self.meta
        if meta.layout_version != self.layout:
            meta = meta.model_copy(update={"layout_version": self.layout})
        meta_json = meta.model_dump_json(indent=2)
        (self._tmp / META_FILE).write_text(meta_json + "\n", encoding="utf-8")
        for name in LAYOUT_FILES[self.layout]:
            fsync_file(self._tmp / name)
        fsync_dir(self._tmp)

    def abort(self) -> None:
        """Discard everything written; ``directory`` is left as it was."""
        self._close_files()
        shutil.rmtree(self._tmp, ignore_errors=True)
        self._done = True

    def __enter__(self) -> RunLogWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


def _in_steps(table: pa.Table) -> pa.Table:
    """A table of :data:`TRAJECTORY_SCHEMA` as :data:`TRAJECTORY_SCHEMA_V3`: each pose value
    as whole steps and their rest, which give it back bit for bit.

    Raises:
        ValueError: a pose is not finite or too far out to be stored in steps.
    """
    columns: dict[str, Any] = {c: table.column(c) for c in ("robot", "source", "t_s")}
    for steps, rest, name, per_unit in _STEP_COLUMNS:
        try:
            columns[steps], columns[rest] = split_steps(
                _arrow.to_numpy(table.column(name)), per_unit
            )
        except ValueError as exc:
            raise ValueError(f"{name}: {exc}") from None
    return _arrow.table(columns, TRAJECTORY_SCHEMA_V3)


def _append_index(m: dict[str, list[Any]], snap: MapSnapshot) -> None:
    """Append the index columns of ``snap`` (time, robot, geometry) to the columns ``m``."""
    g = snap.grid
    m["t_s"].append(float(snap.t_s))
    m["robot"].append(snap.robot)
    m["resolution_m"].append(float(g.resolution_m))
    m["origin_x_m"].append(float(g.origin[0]))
    m["origin_y_m"].append(float(g.origin[1]))
    m["origin_yaw_rad"].append(float(g.origin[2]))
    m["rows"].append(g.rows)
    m["cols"].append(g.cols)


def _same_trajectory(a: Trajectory, b: Trajectory) -> bool:
    """Whether ``a`` and ``b`` hold the same poses, bit for bit."""
    return all(
        x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes()
        for x, y in ((a.t_s, b.t_s), (a.xy_m, b.xy_m), (a.yaw_rad, b.yaw_rad))
    )


def write_runlog(
    runlog: RunLog,
    directory: Path,
    *,
    overwrite: bool = False,
    layout: RunLogLayout = RUNLOG_LAYOUT,
) -> Path:
    """Write ``runlog`` to ``directory`` atomically in ``layout`` (default the current one);
    returns the directory.

    Raises:
        MrscoreError: ``directory`` exists and ``overwrite`` is False.
    """
    with RunLogWriter(directory, runlog.meta, overwrite=overwrite, layout=layout) as w:
        for robot, by_source in runlog.trajectories.items():
            truth, estimate = by_source.get("ground_truth"), by_source.get("estimate")
            if (
                layout >= 2
                and truth is not None
                and estimate is not None
                and _same_trajectory(truth, estimate)
            ):
                # Perfect localisation: the estimate is the ground truth; store it once.
                w._add_trajectory(robot, truth, BOTH_SOURCES)
                continue
            for source, trajectory in by_source.items():
                w.add_trajectory(robot, trajectory, source)
        for snap in runlog.maps:
            w.add_snapshot(snap)
        for event in runlog.events:
            w.add_event(event)
    return Path(directory)


# ---------------------------------------------------------------------- reading


class ParquetMaps:
    """A :class:`~mrscore.runlog.model.MapSource` over ``maps.parquet``: the index is read at
    once, each snapshot's rasters when asked for (one row group is kept in memory)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            self._file = pq.ParquetFile(path)
        except (OSError, pa.ArrowException):
            raise SpecError(
                problem(path, None, None, "is not a readable Parquet file", "rewrite the RunLog")
            ) from None
        # Layout 2 is told by its own column: a maps file can be read without runlog.json.
        self.layout = 2 if "first_known_times" in self._file.schema_arrow.names else 1
        schema = MAP_SCHEMA_V2 if self.layout == 2 else MAP_SCHEMA
        _check_schema(path, self._file.schema_arrow, schema)
        self._raster_columns = [c for c in _RASTER_COLUMNS if c in schema.names]
        index = self._file.read(columns=_MAP_INDEX_COLUMNS)
        self._index = {c: index.column(c).to_pylist() for c in _MAP_INDEX_COLUMNS}
        group_of: list[tuple[int, int]] = []
        for g in range(self._file.num_row_groups):
            group_of.extend((g, i) for i in range(self._file.metadata.row_group(g).num_rows))
        self._by_robot: dict[str, list[int]] = {}
        if None in self._index["robot"]:
            raise SpecError(
                problem(path, "robot", None, "is null", "name the robot of every snapshot")
            )
        for row, robot in enumerate(self._index["robot"]):
            self._by_robot.setdefault(robot, []).append(row)
        for robot, rows in self._by_robot.items():
            rows.sort(key=lambda r: self._index["t_s"][r])
            times = [self._index["t_s"][r] for r in rows]
            if not all(math.isfinite(t) for t in times):
                raise SpecError(
                    problem(
                        path, f"t_s ({robot})", None, "has a non-finite time", "rewrite the RunLog"
                    )
                )
        self._group_of = group_of
        self._cached: tuple[int, pa.Table] | None = None

    def robots(self) -> Sequence[str]:
        return list(self._by_robot)

    def times(self, robot: str) -> Sequence[float]:
        return [self._index["t_s"][r] for r in self._by_robot.get(robot, [])]

    def _row_group(self, g: int) -> pa.Table:
        if self._cached is None or self._cached[0] != g:
            self._cached = (g, self._file.read_row_group(g, columns=self._raster_columns))
        return self._cached[1]

    def _load(self, row: int) -> MapSnapshot:
        ix = self._index
        where = f"{self.path} row {row}"
        rows, cols = int(ix["rows"][row]), int(ix["cols"][row])
        if rows < 0 or cols < 0:
            raise SpecError(
                problem(where, "rows/cols", (rows, cols), "must be >= 0", "rewrite the RunLog")
            )
        g, i = self._group_of[row]
        table = self._row_group(g)
        # Buffers, not bytes: a 4000 x 4000 raster is decompressed without extra copies.
        blob = table.column("data")[i].as_buffer()
        if blob is None:
            raise SpecError(problem(where, "data", None, "is missing", "rewrite the RunLog"))
        encoding = ix["encoding"][row]
        fk_blob = table.column("first_known")[i].as_buffer()
        first_known: npt.NDArray[np.float32] | None = None
        if self.layout == 2:
            if encoding != RAW_ENCODING:
                raise SpecError(
                    problem(
                        where,
                        "encoding",
                        encoding,
                        "unknown raster encoding",
                        f"layout 2 stores rasters as {RAW_ENCODING!r}",
                    )
                )
            if blob.size != rows * cols:
                raise SpecError(
                    problem(
                        where,
                        "data",
                        blob.size,
                        f"holds a raster of another size than {rows} x {cols}",
                        "rewrite the RunLog",
                    )
                )
            data = np.frombuffer(blob, dtype=np.int8).reshape(rows, cols)
            if fk_blob is not None:
                times = table.column("first_known_times")[i].values
                table_bits = (
                    np.zeros(0, np.uint32)
                    if times is None
                    else _arrow.to_numpy(times).astype("<f4").view(np.uint32)
                )
                try:
                    first_known = decode_first_known(fk_blob, table_bits, (rows, cols))
                except ValueError as exc:
                    raise SpecError(
                        problem(where, "first_known", None, str(exc), "rewrite the RunLog")
                    ) from None
        else:
            raw = _decompress(blob, rows * cols, encoding, where)
            data = np.frombuffer(raw, dtype=np.int8).reshape(rows, cols)
            if fk_blob is not None:
                fk_raw = _decompress(fk_blob, rows * cols * 4, encoding, where)
                fk_le = np.frombuffer(fk_raw, dtype="<f4").reshape(rows, cols)
                first_known = fk_le.astype(np.float32, copy=False)
        try:
            grid = OccupancyGrid(
                data=data,
                resolution_m=float(ix["resolution_m"][row]),
                origin=(
                    float(ix["origin_x_m"][row]),
                    float(ix["origin_y_m"][row]),
                    float(ix["origin_yaw_rad"][row]),
                ),
            )
        except ValueError:
            # The only check OccupancyGrid makes on a 2-D raster is the resolution's.
            raise SpecError(
                problem(
                    where,
                    "resolution_m",
                    ix["resolution_m"][row],
                    "must be a positive number of metres",
                    "rewrite the RunLog",
                )
            ) from None
        return MapSnapshot(
            t_s=float(ix["t_s"][row]), robot=ix["robot"][row], grid=grid, first_known_s=first_known
        )

    def snapshot(self, robot: str, index: int) -> MapSnapshot:
        return self._load(self._by_robot[robot][index])

    def __len__(self) -> int:
        return len(self._group_of)

    def __iter__(self) -> Iterator[MapSnapshot]:
        # File order first (cheap on the row-group cache), then a stable sort by time.
        order = sorted(range(len(self._group_of)), key=lambda r: (self._index["t_s"][r], r))
        for row in order:
            yield self._load(row)


def _check_schema(path: Path, actual: pa.Schema, expected: pa.Schema) -> None:
    for f in expected:
        idx = actual.get_field_index(f.name)
        if idx < 0:
            raise SpecError(
                problem(path, f.name, None, "column is missing", f"write it as {f.type}")
            )
        got = actual.field(idx).type
        if not got.equals(f.type):
            raise SpecError(
                problem(path, f.name, str(got), f"column has the wrong type; expected {f.type}")
            )


def _read_meta(directory: Path) -> RunMeta:
    from mrscore.spec.loader import load_document

    path = directory / META_FILE
    doc = load_document(path)
    if not isinstance(doc, RunMeta):
        raise SpecError(
            problem(
                path, "kind", getattr(doc, "kind", None), "is not a RunLog", "kind must be runlog"
            )
        )
    return doc


def _read_trajectories(
    directory: Path, layout: RunLogLayout = 1
) -> dict[str, dict[PoseSource, Trajectory]]:
    path = directory / TRAJECTORIES_FILE
    try:
        with pq.ParquetFile(path) as file:  # read_table imports pyarrow.dataset (0.05 s)
            table = file.read()
    except (OSError, pa.ArrowException):
        raise SpecError(
            problem(path, None, None, "is not a readable Parquet file", "rewrite the RunLog")
        ) from None
    _check_schema(path, table.schema, TRAJECTORY_SCHEMA_V3 if layout == 3 else TRAJECTORY_SCHEMA)
    out: dict[str, dict[PoseSource, Trajectory]] = {}
    if table.num_rows == 0:
        return out
    robot_codes = table.column("robot").combine_chunks().dictionary_encode()
    source_codes = table.column("source").combine_chunks().dictionary_encode()
    robot_names = robot_codes.dictionary.to_pylist()
    source_names = source_codes.dictionary.to_pylist()
    known_sources = {*_POSE_SOURCES, BOTH_SOURCES} if layout >= 2 else set(_POSE_SOURCES)
    bad_source = set(source_names) - known_sources
    if bad_source:
        raise SpecError(
            problem(
                path,
                "source",
                sorted(str(b) for b in bad_source)[0],
                "unknown pose source",
                "use 'ground_truth' or 'estimate'"
                + (f" (or {BOTH_SOURCES!r})" if layout >= 2 else ""),
            )
        )
    if None in robot_names:
        raise SpecError(problem(path, "robot", None, "is null", "name the robot of every pose"))
    if layout == 3:
        cols = {"t_s": _arrow.to_numpy(table.column("t_s"))}
        for steps, rest, name, per_unit in _STEP_COLUMNS:
            a, b = table.column(steps), table.column(rest)
            if a.null_count == 0:
                cols[name] = join_steps(_arrow.to_numpy(a), _arrow.to_numpy(b), per_unit)
            else:
                # A null reads as NaN (as a null rest does): refused below as a non-finite pose.
                whole = _arrow.to_numpy(a)
                known = np.nan_to_num(whole).astype(np.int64)
                cols[name] = join_steps(known, _arrow.to_numpy(b), per_unit)
                cols[name][np.isnan(whole)] = np.nan
    else:
        cols = {c: _arrow.to_numpy(table.column(c)) for c in ("t_s", "x_m", "y_m", "yaw_rad")}
    key = _arrow.to_numpy(robot_codes.indices).astype(np.int64) * len(source_names)
    key += _arrow.to_numpy(source_codes.indices).astype(np.int64)
    # One sort by (robot/source, time) groups every trajectory into a contiguous run.
    by_key_time = np.lexsort((cols["t_s"], key))
    sorted_keys = key[by_key_time]
    bounds = np.flatnonzero(np.diff(sorted_keys)) + 1
    for sel in np.split(by_key_time, bounds):
        code = int(key[sel[0]])
        robot = str(robot_names[code // len(source_names)])
        source = str(source_names[code % len(source_names)])
        t = cols["t_s"][sel]
        values = np.stack([t, cols["x_m"][sel], cols["y_m"][sel], cols["yaw_rad"][sel]])
        field = f"{robot}/{source}"
        if not np.isfinite(values).all():
            raise SpecError(problem(path, field, None, "has non-finite poses", "drop or fix them"))
        if t.size > 1 and not (np.diff(t) > 0).all():
            dup = float(t[1:][np.diff(t) <= 0][0])
            raise SpecError(
                problem(
                    path, f"{field} t_s", dup, "time stamps repeat", "keep one pose per instant"
                )
            )
        xy = np.stack([values[1], values[2]], axis=1)
        sources: tuple[PoseSource, ...] = (
            _POSE_SOURCES
            if source == BOTH_SOURCES
            else ("ground_truth",)
            if source == "ground_truth"
            else ("estimate",)
        )
        mine = out.setdefault(robot, {})
        for src in sources:
            if src in mine:
                raise SpecError(
                    problem(
                        path,
                        f"{robot}/{source}",
                        None,
                        f"repeats the robot's {src} poses",
                        f"store them once, as {src} or as {BOTH_SOURCES}",
                    )
                )
            mine[src] = Trajectory(
                t_s=t.copy(), xy_m=xy.copy(), yaw_rad=values[3].copy(), source=src
            )
    return out


def _event_lines(directory: Path, layout: RunLogLayout) -> tuple[Path, list[str]]:
    if layout == 1:
        path = directory / EVENTS_FILE
        with path.open(encoding="utf-8") as fh:
            return path, fh.readlines()
    path = directory / EVENTS_FILE_ZST
    try:
        with pa.input_stream(str(path), compression="zstd") as stream:
            raw = stream.read()
        text = raw.decode("utf-8")
    except (OSError, pa.ArrowException, UnicodeDecodeError):
        raise SpecError(
            problem(path, None, None, "is not zstd-compressed UTF-8 text", "rewrite the RunLog")
        ) from None
    return path, text.splitlines(keepends=True)


def _read_events(directory: Path, layout: RunLogLayout = 1) -> list[RunEvent]:
    path, lines = _event_lines(directory, layout)
    events: list[RunEvent] = []
    for n, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        where = f"{path}:{n}"
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as exc:
            raise SpecError(
                problem(where, None, None, f"is not JSON ({exc.msg})", "one JSON object per line")
            ) from None
        if not isinstance(obj, Mapping):
            raise SpecError(problem(where, None, None, "is not a JSON object", "write {...}"))
        t = obj.get("t_s")
        kind = obj.get("kind")
        robot = obj.get("robot")
        data = obj.get("data") or {}
        if isinstance(t, bool) or not isinstance(t, int | float) or not math.isfinite(t):
            raise SpecError(problem(where, "t_s", t, "must be a finite number of seconds"))
        if not isinstance(kind, str) or not kind:
            raise SpecError(problem(where, "kind", kind, "must be a non-empty string"))
        if robot is not None and not isinstance(robot, str):
            raise SpecError(problem(where, "robot", robot, "must be a string or null"))
        if not isinstance(data, dict):
            raise SpecError(problem(where, "data", data, "must be a JSON object"))
        events.append(RunEvent(t_s=float(t), kind=kind, robot=robot, data=data))
    return events


def read_runlog(directory: Path) -> RunLog:
    """Read the RunLog in ``directory``: metadata, trajectories and events now, map rasters
    on demand.

    Raises:
        SpecError: a file is missing, unreadable or breaks the format (one line naming it).
        SpecVersionError: ``runlog.json`` is of a newer or unknown version.
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise SpecError(
            problem(
                directory,
                None,
                None,
                "is not a RunLog directory",
                "give the folder holding runlog.json",
            )
        )
    if not (directory / META_FILE).is_file():
        raise SpecError(
            problem(
                directory / META_FILE,
                None,
                None,
                "is missing",
                "a RunLog holds " + ", ".join(FILES),
            )
        )
    meta = _read_meta(directory)
    layout = meta.layout_version
    files = LAYOUT_FILES[layout]
    for name in files:
        if not (directory / name).is_file():
            raise SpecError(
                problem(
                    directory / name,
                    None,
                    None,
                    "is missing",
                    "a RunLog holds " + ", ".join(files) + f" (layout {layout})",
                )
            )
    maps = ParquetMaps(directory / MAPS_FILE)
    if maps.layout != MAPS_LAYOUT[layout]:
        raise SpecError(
            problem(
                directory / MAPS_FILE,
                None,
                None,
                f"is of layout {maps.layout}, runlog.json says layout_version {layout}",
                "rewrite the RunLog",
            )
        )
    trajectories = _read_trajectories(directory, layout)
    events = _read_events(directory, layout)
    return RunLog(meta=meta, trajectories=trajectories, maps=maps, events=events)
