"""The long-form results table: columns, values, round trip, validation, appending."""

from __future__ import annotations

from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from scoring_world import box_run, setup_body, write_box

from mrscore.errors import ScoringError, SpecError, SpecVersionError
from mrscore.scoring.results import (
    COLUMNS,
    algorithm_name,
    append_results,
    read_results,
    scorecards_to_table,
    terrain_of,
    write_results,
)
from mrscore.scoring.score import score_run
from mrscore.spec.scorecard import ScoreCard
from mrscore.spec.setup import Setup

EXPECTED = [
    "results_version",
    "setup_id",
    "setup_hash",
    "sweep_id",
    "terrain",
    "fleet_size",
    "explorer",
    "merger",
    "algorithm",
    "run_id",
    "run_index",
    "seed",
    "status",
    "metric",
    "metric_version",
    "value",
    "unit",
    "censored",
]


@pytest.fixture
def world(tmp_path: Path) -> tuple[Setup, list[ScoreCard]]:
    ok = write_box(tmp_path / "ok")
    failing = write_box(tmp_path / "fail", target_explored_fraction=0.99)
    cards = [
        score_run(box_run(ok, run_id="a", run_index=0), ok),
        score_run(
            box_run(failing, run_id="b", run_index=1, algorithm={"name": "mine", "explorer": "x"}),
            failing,
        ),
    ]
    # Both setups share the id test/box-v1; the failing one's hash differs, so keep it apart.
    return failing, cards


def test_columns_and_rows(world: tuple[Setup, list[ScoreCard]]) -> None:
    setup, cards = world
    table = scorecards_to_table(cards, [setup])
    assert list(table.schema.names) == EXPECTED == list(COLUMNS)
    assert table.num_rows == sum(len(c.metrics) for c in cards)
    rows = table.to_pylist()
    first = rows[0]
    assert first["results_version"] == 1
    assert (first["terrain"], first["fleet_size"], first["algorithm"]) == (
        "box",
        2,
        "nearest_frontier+greedy",
    )
    assert (first["run_id"], first["run_index"], first["seed"], first["status"]) == (
        "a",
        0,
        3,
        "success",
    )
    assert first["metric"] == "exploration_time" and first["unit"] == "s"
    time_b = next(r for r in rows if r["run_id"] == "b" and r["metric"] == "exploration_time")
    assert (time_b["status"], time_b["censored"], time_b["value"], time_b["algorithm"]) == (
        "failed",
        True,
        100.0,
        "mine",
    )
    assert {r["metric"] for r in rows} >= {"map_quality", "robot_distance/robot_0"}
    assert all(r["sweep_id"] is None for r in rows)
    assert (
        scorecards_to_table(cards, {setup.id: setup}, sweep_id="s1")
        .column("sweep_id")
        .to_pylist()[0]
        == "s1"
    )


def test_terrain_and_algorithm_names() -> None:
    body = setup_body()
    body.pop("labels")
    plain = Setup.model_validate({**body, "id": "paper2015/maze-n11-v3"})
    assert terrain_of(plain) == "maze-n11"
    assert (
        algorithm_name({"explorer": "nearest_frontier", "merger": "greedy"})
        == "nearest_frontier+greedy"
    )
    assert algorithm_name({"name": "mine", "explorer": "x"}) == "mine"
    assert algorithm_name({}) == "unknown"


def test_a_card_without_its_setup(world: tuple[Setup, list[ScoreCard]]) -> None:
    _, cards = world
    with pytest.raises(ScoringError, match="setup_id = 'test/box-v1': no such setup was given"):
        scorecards_to_table(cards, [])


def test_round_trip_and_validation(world: tuple[Setup, list[ScoreCard]], tmp_path: Path) -> None:
    setup, cards = world
    table = scorecards_to_table(cards, [setup])
    path = write_results(table, tmp_path / "out" / "results.parquet")
    assert [p.name for p in path.parent.iterdir()] == ["results.parquet"]
    back = read_results(path)
    assert back.equals(table)
    pq.write_table(table.drop_columns(["censored"]), tmp_path / "short.parquet")
    with pytest.raises(SpecError, match="missing column 'censored'"):
        read_results(tmp_path / "short.parquet")
    newer = table.set_column(0, "results_version", pa.array([2] * table.num_rows, pa.int64()))
    pq.write_table(newer, tmp_path / "newer.parquet")
    with pytest.raises(
        SpecVersionError,
        match="results_version = 2: is newer than the results version this mrscore reads",
    ):
        read_results(tmp_path / "newer.parquet")
    with pytest.raises(SpecError, match="unexpected column 'extra'"):
        write_results(
            table.append_column("extra", pa.array([1] * table.num_rows)), tmp_path / "x.parquet"
        )
    (tmp_path / "junk.parquet").write_bytes(b"junk")
    with pytest.raises(SpecError, match="is not a readable Parquet file"):
        read_results(tmp_path / "junk.parquet")


def test_append_replaces_the_rows_of_a_run(
    world: tuple[Setup, list[ScoreCard]], tmp_path: Path
) -> None:
    setup, cards = world
    path = tmp_path / "results.parquet"
    append_results(path, cards[:1], [setup])
    append_results(path, cards, [setup])
    table = read_results(path)
    assert table.num_rows == sum(len(c.metrics) for c in cards)
    assert sorted(set(table.column("run_id").to_pylist())) == ["a", "b"]


def test_wrong_types_and_missing_files(
    world: tuple[Setup, list[ScoreCard]], tmp_path: Path
) -> None:
    setup, cards = world
    table = scorecards_to_table(cards, [setup])
    i = table.schema.get_field_index("fleet_size")
    bad = table.set_column(i, "fleet_size", pa.array(["two"] * table.num_rows))
    with pytest.raises(SpecError, match="columns: has the wrong types"):
        write_results(bad, tmp_path / "bad.parquet")
    with pytest.raises(SpecError, match=r"does not exist; give the path of a results\.parquet"):
        read_results(tmp_path / "none.parquet")
