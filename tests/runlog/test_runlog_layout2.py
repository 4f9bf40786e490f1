"""RunLog layout 2 (float64 poses, compact maps and events) against layout 1: the same runs,
the same scores.

``data/two-rooms-layout1`` is a RunLog of layout 1 with its scorecard, both written by mrscore
before layout 2 existed (the two-rooms example setup, seed 1, its timeout cut to 30 s): it must
keep reading and scoring the same.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from mrscore.errors import SpecError
from mrscore.runlog import io as runlog_io
from mrscore.runlog.io import read_runlog, write_runlog
from mrscore.runlog.model import RunLog
from mrscore.scoring.score import read_scorecard, score_run
from mrscore.setups.registry import default_registry
from mrscore.spec.loader import load_setup
from mrscore.spec.scorecard import ScoreCard
from mrscore.spec.setup import Setup

DATA = Path(__file__).parent / "data"
OLD_RUN = DATA / "two-rooms-layout1"
EXAMPLE_SETUP = (
    Path(__file__).parents[2] / "docs" / "examples" / "two-rooms" / "two-rooms.setup.yaml"
)


def short(setup: Setup, timeout_s: float) -> Setup:
    proto = setup.protocol.model_copy(update={"timeout_s": timeout_s})
    return setup.model_copy(update={"protocol": proto})


def content(log: RunLog) -> Iterator[object]:
    """Everything a RunLog holds, as comparable values (arrays as dtype, shape and bytes)."""

    def arr(a: np.ndarray | None) -> object:  # type: ignore[type-arg]
        return None if a is None else (a.dtype.str, a.shape, np.ascontiguousarray(a).tobytes())

    yield log.meta.model_dump(exclude={"layout_version"})
    for robot in sorted(log.trajectories):
        for source in sorted(log.trajectories[robot]):
            tr = log.trajectories[robot][source]
            yield robot, source, tr.source, arr(tr.t_s), arr(tr.xy_m), arr(tr.yaw_rad)
    for snap in log.maps:
        g = snap.grid
        yield snap.t_s, snap.robot, g.resolution_m, g.origin, arr(g.data), arr(snap.first_known_s)
    yield [(e.t_s, e.kind, e.robot, e.data) for e in log.events]


def card_json(card: ScoreCard) -> dict[str, object]:
    return card.model_dump(mode="json", exclude={"software"})


@pytest.fixture(scope="module")
def simulated() -> tuple[Setup, RunLog, ScoreCard]:
    from mrscore.sim import simulate

    setup = short(default_registry().get("paper2015/loop-n2-v1"), 20.0)
    log = simulate(setup, explorer="nearest_frontier", merger="greedy", seed=2015, run_index=0)
    return setup, log, score_run(log, setup)


def test_a_simulated_run_reads_back_bit_for_bit_and_scores_the_same(
    tmp_path: Path, simulated: tuple[Setup, RunLog, ScoreCard]
) -> None:
    setup, log, card = simulated
    out = write_runlog(log, tmp_path / "run", layout=2)
    assert sorted(p.name for p in out.iterdir()) == sorted(runlog_io.LAYOUT_FILES[2])
    back = read_runlog(out)
    assert back.meta.layout_version == 2
    assert list(content(back)) == list(content(log))
    assert card_json(score_run(back, setup)) == card_json(card)
    # The paper's robots localise perfectly: each trajectory is stored once for both sources.
    sources = set(
        pq.read_table(out / "trajectories.parquet", columns=["source"])["source"].to_pylist()
    )
    assert sources == {runlog_io.BOTH_SOURCES}
    # And layout 1, still written on request, holds the same.
    old = read_runlog(write_runlog(log, tmp_path / "old", layout=1))
    assert old.meta.layout_version == 1
    assert list(content(old)) == list(content(log))
    assert card_json(score_run(old, setup)) == card_json(card)


def test_a_layout1_runlog_still_reads_and_scores_as_it_was_scored(tmp_path: Path) -> None:
    setup = short(load_setup(EXAMPLE_SETUP), 30.0)
    old = read_runlog(OLD_RUN)
    assert old.meta.layout_version == 1
    stored = read_scorecard(OLD_RUN / "scorecard.json")
    assert card_json(score_run(old, setup)) == card_json(stored)
    # Rewritten in layout 2 it holds the same and scores the same.
    new = read_runlog(write_runlog(old, tmp_path / "new", layout=2))
    assert new.meta.layout_version == 2
    assert list(content(new)) == list(content(old))
    assert card_json(score_run(new, setup)) == card_json(stored)
    sources = set(pq.read_table(tmp_path / "new" / "trajectories.parquet")["source"].to_pylist())
    assert sources == {runlog_io.BOTH_SOURCES}


@pytest.fixture
def written(tmp_path: Path) -> Path:
    return write_runlog(read_runlog(OLD_RUN), tmp_path / "run", layout=2)


def test_broken_compressed_events_are_one_line(written: Path) -> None:
    (written / "events.jsonl.zst").write_bytes(b"not zstd")
    with pytest.raises(SpecError, match=r"events\.jsonl\.zst: is not zstd-compressed") as exc:
        read_runlog(written)
    assert "\n" not in str(exc.value)


def test_a_bad_event_line_is_named_by_its_number(written: Path) -> None:
    with pa.CompressedOutputStream(str(written / "events.jsonl.zst"), "zstd") as out:
        out.write(b'{"t_s": 1.0, "kind": "goal"}\n{"t_s": -1, "kind": ""}\n')
    with pytest.raises(SpecError, match=r"events\.jsonl\.zst:2: kind = '': must be a non-empty"):
        read_runlog(written)


def test_an_index_past_the_time_table_is_one_line(written: Path) -> None:
    table = pq.read_table(written / "maps.parquet")
    k = table.schema.get_field_index("first_known_times")
    short_tables = [None if t is None else t[:1] for t in table.column(k).to_pylist()]
    table = table.set_column(k, "first_known_times", pa.array(short_tables, pa.list_(pa.float32())))
    pq.write_table(table, written / "maps.parquet")
    log = read_runlog(written)
    robot = next(r for r in log.maps.robots() if r != "merged")
    with pytest.raises(SpecError, match=r"row \d+: first_known: an index \(\d+\) points past"):
        log.maps.snapshot(robot, 0)


def test_files_of_another_layout_than_runlog_json_says_are_refused(written: Path) -> None:
    doc = json.loads((written / "runlog.json").read_text())
    doc["layout_version"] = 1
    (written / "runlog.json").write_text(json.dumps(doc))
    with pytest.raises(
        SpecError, match=r"events\.jsonl: is missing; a RunLog holds .* \(layout 1\)"
    ):
        read_runlog(written)
    (written / "events.jsonl").write_text("")
    with pytest.raises(
        SpecError, match=r"maps\.parquet: is of layout 2, runlog\.json says layout_version 1"
    ):
        read_runlog(written)
