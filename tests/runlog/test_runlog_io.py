"""RunLogs on disk: round trips in the three layouts, laziness, atomic writes and one-line
errors for broken files (those of layout 1's files here; layout 2's and 3's own in
test_runlog_layout2.py and test_runlog_layout3.py)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Literal

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from mrscore.errors import MrscoreError, SpecError, SpecVersionError
from mrscore.maps.grid import OccupancyGrid
from mrscore.runlog import io as runlog_io
from mrscore.runlog.io import ParquetMaps, RunLogWriter, read_runlog, write_runlog
from mrscore.runlog.model import MERGED, InMemoryMaps, MapSnapshot, RunEvent, RunLog
from mrscore.spec.runlog import AlgorithmInfo, RunMeta
from mrscore.trajectories.trajectory import PoseSource, Trajectory


def meta(**kw: object) -> RunMeta:
    base: dict[str, object] = {
        "run_id": "run-0",
        "setup_id": "test/box-v1",
        "setup_hash": "ab" * 32,
        "algorithm": AlgorithmInfo(explorer="nearest_frontier", merger="greedy"),
        "seed": 7,
        "run_index": 0,
        "robots": ("robot_0", "robot_1"),
        "end_time_s": 3.0,
        "notes": {"k": [1, 2]},
    }
    base.update(kw)
    return RunMeta.model_validate(base)


def growing_maps() -> list[MapSnapshot]:
    """Maps that grow and move between snapshots, one with first-known times, a merged one."""
    rng = np.random.default_rng(0)
    out = []
    for i, shape in enumerate([(3, 4), (5, 4), (6, 7)]):
        data = rng.choice(np.array([-1, 0, 37, 100], np.int8), size=shape)
        fk = None
        if i == 2:
            fk = rng.uniform(0, 3, size=shape).astype(np.float32)
            fk[0, 0] = np.nan
        grid = OccupancyGrid(data, 0.05 * (i + 1), (-1.0 * i, 0.5 * i, 0.1 * i))
        out.append(MapSnapshot(float(i), "robot_0", grid, fk))
    out.append(MapSnapshot(2.5, MERGED, OccupancyGrid(np.zeros((2, 2), np.int8), 0.1)))
    return out


def sample_runlog() -> RunLog:
    t = np.array([0.0, 0.5, 1.0, 2.0])
    xy = np.array([[0, 0], [0.1, 0], [0.2, 0.1], [0.3, 0.3]], float)
    trajectories: dict[str, dict[PoseSource, Trajectory]] = {
        "robot_0": {
            "ground_truth": Trajectory(t, xy, np.array([0, 0.1, 0.2, 0.3])),
            "estimate": Trajectory(t + 0.01, xy + 0.02, np.zeros(4), source="estimate"),
        },
        "robot_1": {"ground_truth": Trajectory(t, xy * 2, np.ones(4))},
    }
    events = [
        RunEvent(0.5, "goal", "robot_0", {"x_m": 1.0, "y_m": 2.0}),
        RunEvent(1.0, "collision", "robot_1"),
        RunEvent(2.0, "exchange", None, {"from": "robot_0", "to": "robot_1"}),
    ]
    return RunLog(meta(), trajectories, InMemoryMaps(growing_maps()), events)


def assert_same(a: RunLog, b: RunLog) -> None:
    # The layout says how the RunLog was stored, not what it holds.
    assert a.meta.model_copy(update={"layout_version": b.meta.layout_version}) == b.meta
    assert a.trajectories.keys() == b.trajectories.keys()
    for robot, by_source in a.trajectories.items():
        assert by_source.keys() == b.trajectories[robot].keys()
        for source, tr in by_source.items():
            other = b.trajectories[robot][source]
            assert other.source == tr.source
            np.testing.assert_array_equal(other.t_s, tr.t_s)
            np.testing.assert_array_equal(other.xy_m, tr.xy_m)
            np.testing.assert_array_equal(other.yaw_rad, tr.yaw_rad)
    assert sorted(a.maps.robots()) == sorted(b.maps.robots())
    for robot in a.maps.robots():
        assert list(a.maps.times(robot)) == list(b.maps.times(robot))
        for k in range(len(a.maps.times(robot))):
            sa, sb = a.maps.snapshot(robot, k), b.maps.snapshot(robot, k)
            assert (sa.t_s, sa.robot) == (sb.t_s, sb.robot)
            assert sa.grid.resolution_m == sb.grid.resolution_m
            assert sa.grid.origin == sb.grid.origin
            np.testing.assert_array_equal(sa.grid.data, sb.grid.data)
            if sa.first_known_s is None:
                assert sb.first_known_s is None
            else:
                assert sb.first_known_s is not None
                np.testing.assert_array_equal(sa.first_known_s, sb.first_known_s)
    assert a.events == b.events


@pytest.mark.parametrize("layout", [1, 2, 3])
def test_round_trip_is_exact_and_lazy(tmp_path: Path, layout: Literal[1, 2, 3]) -> None:
    original = sample_runlog()
    out = write_runlog(original, tmp_path / "run", layout=layout)
    assert sorted(p.name for p in out.iterdir()) == sorted(runlog_io.LAYOUT_FILES[layout])
    back = read_runlog(out)
    assert back.meta.layout_version == layout
    assert isinstance(back.maps, ParquetMaps)
    assert back.maps._cached is None  # nothing decompressed yet
    assert list(back.maps.times("robot_0")) == [0.0, 1.0, 2.0]
    assert back.maps._cached is None
    assert_same(original, back)
    assert [s.t_s for s in back.maps] == [0.0, 1.0, 2.0, 2.5]
    # Only the RunLog is left in the parent: no temporary sibling.
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


@pytest.mark.parametrize("layout", [1, 2, 3])
def test_incremental_writer_flushes_in_chunks(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, layout: Literal[1, 2, 3]
) -> None:
    monkeypatch.setattr(runlog_io, "_POSE_ROWS_PER_GROUP", 3)
    monkeypatch.setattr(runlog_io, "_MAP_ROWS_PER_GROUP", 2)
    snaps = growing_maps()
    with RunLogWriter(tmp_path / "run", meta(status="timeout"), layout=layout) as w:
        for i in range(10):
            # Two robots interleaved, as a simulator appends them.
            w.add_pose("robot_0", "ground_truth", i * 0.2, i, 0.0, 0.0)
            w.add_pose("robot_1", "estimate", i * 0.2, 0.0, -i, 1.0)
            if i < len(snaps):
                w.add_snapshot(snaps[i])
        w.add_event(RunEvent(1.0, "collision", "robot_1"))
        w.set_meta(meta(status="completed", end_time_s=1.8))
        assert not (tmp_path / "run").exists()  # nothing visible before the end
    back = read_runlog(tmp_path / "run")
    assert back.meta.status == "completed" and back.meta.end_time_s == 1.8
    tr = back.trajectories["robot_1"]["estimate"]
    np.testing.assert_allclose(tr.t_s, np.arange(10) * 0.2)
    np.testing.assert_array_equal(tr.xy_m[:, 1], -np.arange(10.0))
    assert pq.ParquetFile(tmp_path / "run" / "maps.parquet").num_row_groups == 2
    for robot in back.maps.robots():
        for k, t in enumerate(back.maps.times(robot)):
            snap = back.maps.snapshot(robot, k)
            want = next(s for s in snaps if s.robot == robot and s.t_s == t)
            np.testing.assert_array_equal(snap.grid.data, want.grid.data)


def test_a_failing_write_leaves_nothing(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError, match="boom"), RunLogWriter(tmp_path / "run", meta()) as w:
        w.add_pose("robot_0", "ground_truth", 0.0, 0.0, 0.0, 0.0)
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_an_existing_runlog_is_never_half_overwritten(tmp_path: Path) -> None:
    first = write_runlog(sample_runlog(), tmp_path / "run")
    with pytest.raises(
        MrscoreError, match=r"run: already exists; choose a new directory or pass overwrite=True"
    ):
        write_runlog(sample_runlog(), first)
    with pytest.raises(RuntimeError), RunLogWriter(first, meta(run_id="other"), overwrite=True):
        raise RuntimeError("crash while writing the replacement")
    assert read_runlog(first).meta.run_id == "run-0"
    write_runlog(RunLog(meta(run_id="other"), {}, InMemoryMaps()), first, overwrite=True)
    assert read_runlog(first).meta.run_id == "other"
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


@pytest.fixture
def written(tmp_path: Path) -> Path:
    """A RunLog of layout 1, whose files the tests below break by hand."""
    return write_runlog(sample_runlog(), tmp_path / "run", layout=1)


def one_line(exc: pytest.ExceptionInfo[BaseException]) -> str:
    text = str(exc.value)
    assert "\n" not in text
    return text


def test_missing_directory_and_files(tmp_path: Path, written: Path) -> None:
    with pytest.raises(SpecError, match="is not a RunLog directory") as exc:
        read_runlog(tmp_path / "nope")
    one_line(exc)
    (written / "maps.parquet").unlink()
    with pytest.raises(
        SpecError, match=r"maps\.parquet: is missing; a RunLog holds runlog\.json"
    ) as exc:
        read_runlog(written)
    one_line(exc)


def test_corrupt_parquet(written: Path) -> None:
    (written / "trajectories.parquet").write_bytes(b"not parquet at all")
    with pytest.raises(
        SpecError, match=r"trajectories\.parquet: is not a readable Parquet file"
    ) as exc:
        read_runlog(written)
    one_line(exc)


def test_corrupt_raster_is_reported_when_read(written: Path) -> None:
    table = pq.read_table(written / "maps.parquet")
    data = table.column("data").to_pylist()
    data[0] = b"garbage"
    table = table.set_column(
        table.schema.get_field_index("data"), "data", pa.array(data, pa.large_binary())
    )
    pq.write_table(table, written / "maps.parquet")
    back = read_runlog(written)
    with pytest.raises(SpecError, match=r"row 0: data: the raster cannot be decompressed") as exc:
        back.maps.snapshot("robot_0", 0)
    one_line(exc)


def test_missing_column(written: Path) -> None:
    table = pq.read_table(written / "maps.parquet").drop_columns(["origin_yaw_rad"])
    pq.write_table(table, written / "maps.parquet")
    with pytest.raises(SpecError, match=r"maps\.parquet: origin_yaw_rad: column is missing") as exc:
        read_runlog(written)
    one_line(exc)


def test_repeated_time_stamps(written: Path) -> None:
    table = pq.read_table(written / "trajectories.parquet")
    t = table.column("t_s").to_pylist()
    t[1] = t[0]
    table = table.set_column(2, "t_s", pa.array(t, pa.float64()))
    pq.write_table(table, written / "trajectories.parquet")
    with pytest.raises(
        SpecError, match=r"robot_0/ground_truth t_s = 0\.0: time stamps repeat"
    ) as exc:
        read_runlog(written)
    one_line(exc)


def test_unknown_pose_source(written: Path) -> None:
    table = pq.read_table(written / "trajectories.parquet")
    table = table.set_column(1, "source", pa.array(["slam"] * table.num_rows, pa.string()))
    pq.write_table(table, written / "trajectories.parquet")
    with pytest.raises(SpecError, match="source = 'slam': unknown pose source"):
        read_runlog(written)


def test_newer_version_is_refused(written: Path) -> None:
    doc = json.loads((written / "runlog.json").read_text())
    doc["spec_version"] = 2
    (written / "runlog.json").write_text(json.dumps(doc))
    with pytest.raises(SpecVersionError, match=r"newer format.*upgrade mrscore") as exc:
        read_runlog(written)
    one_line(exc)


def test_bad_event_lines(written: Path) -> None:
    (written / "events.jsonl").write_text('{"t_s": 1.0, "kind": "goal"}\n{oops\n')
    with pytest.raises(SpecError, match=r"events\.jsonl:2: is not JSON") as exc:
        read_runlog(written)
    one_line(exc)
    (written / "events.jsonl").write_text('{"t_s": "soon", "kind": "goal"}\n')
    with pytest.raises(SpecError, match=r"events\.jsonl:1: t_s = 'soon': must be a finite number"):
        read_runlog(written)


def test_first_known_of_the_wrong_shape_is_refused(tmp_path: Path) -> None:
    snap = MapSnapshot(
        0.0, "robot_0", OccupancyGrid(np.zeros((2, 2), np.int8), 1.0), np.zeros((3, 3), np.float32)
    )
    with (
        pytest.raises(ValueError, match="first_known_s"),
        RunLogWriter(tmp_path / "run", meta()) as w,
    ):
        w.add_snapshot(snap)
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("[1, 2]", r"events\.jsonl:1: is not a JSON object"),
        ('{"t_s": 1.0, "kind": ""}', r"kind = '': must be a non-empty string"),
        ('{"t_s": 1.0, "kind": "goal", "robot": 3}', r"robot = 3: must be a string or null"),
        ('{"t_s": 1.0, "kind": "goal", "data": [1]}', r"data = \[1\]: must be a JSON object"),
        ('{"t_s": NaN, "kind": "goal"}', r"t_s = nan: must be a finite number of seconds"),
    ],
)
def test_event_fields_are_checked(written: Path, line: str, message: str) -> None:
    (written / "events.jsonl").write_text(line + "\n")
    with pytest.raises(SpecError, match=message) as exc:
        read_runlog(written)
    one_line(exc)


def test_map_index_problems(written: Path) -> None:
    table = pq.read_table(written / "maps.parquet")
    robots = table.column("robot").to_pylist()
    robots[0] = None
    pq.write_table(
        table.set_column(1, "robot", pa.array(robots, pa.string())), written / "maps.parquet"
    )
    with pytest.raises(SpecError, match=r"maps\.parquet: robot: is null; name the robot"):
        read_runlog(written)
    pq.write_table(
        table.set_column(6, "rows", pa.array([1.5] * table.num_rows, pa.float64())),
        written / "maps.parquet",
    )
    with pytest.raises(
        SpecError, match=r"rows = 'double': column has the wrong type; expected int32"
    ):
        read_runlog(written)
    (written / "maps.parquet").write_bytes(b"PAR1 but not really")
    with pytest.raises(SpecError, match=r"maps\.parquet: is not a readable Parquet file"):
        read_runlog(written)


def test_non_finite_poses(written: Path) -> None:
    table = pq.read_table(written / "trajectories.parquet")
    x = table.column("x_m").to_pylist()
    x[0] = float("inf")
    pq.write_table(
        table.set_column(3, "x_m", pa.array(x, pa.float64())), written / "trajectories.parquet"
    )
    with pytest.raises(SpecError, match="robot_0/ground_truth: has non-finite poses"):
        read_runlog(written)


def test_runlog_json_of_another_kind(written: Path) -> None:
    (written / "runlog.json").write_text(
        json.dumps(
            {
                "kind": "scorecard",
                "spec_version": 1,
                "run_id": "r",
                "setup_id": "a/b-v1",
                "setup_hash": "h",
                "status": "success",
                "metrics": {},
            }
        )
    )
    with pytest.raises(SpecError, match=r"runlog\.json: kind = 'scorecard': is not a RunLog"):
        read_runlog(written)


def test_a_raster_of_the_wrong_size_is_refused(written: Path) -> None:
    table = pq.read_table(written / "maps.parquet")
    rows = table.column("rows").to_pylist()
    rows[0] += 1
    pq.write_table(
        table.set_column(6, "rows", pa.array(rows, pa.int32())), written / "maps.parquet"
    )
    with pytest.raises(SpecError, match=r"row 0: data: the raster cannot be decompressed"):
        read_runlog(written).maps.snapshot("robot_0", 0)


@pytest.mark.parametrize(
    ("column", "value", "message"),
    [
        ("encoding", "lz4", r"encoding = 'lz4': unknown raster encoding; use 'zstd'"),
        ("rows", -3, r"rows/cols = \(-3, 4\): must be >= 0"),
        ("resolution_m", 0.0, r"row 0: resolution_m = 0\.0: must be a positive number of metres"),
    ],
)
def test_bad_snapshot_fields(written: Path, column: str, value: object, message: str) -> None:
    table = pq.read_table(written / "maps.parquet")
    i = table.schema.get_field_index(column)
    values = table.column(column).to_pylist()
    values[0] = value
    table = table.set_column(i, column, pa.array(values, table.schema.field(i).type))
    pq.write_table(table, written / "maps.parquet")
    with pytest.raises(SpecError, match=message) as exc:
        read_runlog(written).maps.snapshot("robot_0", 0)
    one_line(exc)
