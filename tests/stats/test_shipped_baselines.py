"""The baselines shipped with mrscore (a family's whole paper sweep, docs/reproduction.md) are
what this version simulates: a sample of their runs is run again and must give the shipped
scores exactly."""

from __future__ import annotations

from pathlib import Path

import pytest

from mrscore.leaderboard.site import SHIPPED_BASELINES, shipped_baselines
from mrscore.scoring.results import read_results
from mrscore.scoring.score import score_run
from mrscore.setups.registry import default_registry
from mrscore.sim import simulate
from mrscore.spec.scorecard import PAPER_METRICS

#: Short runs, one per merger: (setup, merger, run index).
SAMPLE = (
    ("loop-n6-v1", "greedy", 0),
    ("loop-n10-v1", "probabilistic", 3),
)


def test_the_shipped_baselines_are_whole_sweeps() -> None:
    tables = shipped_baselines()
    assert [p.parent.name for p in tables][:1] == ["paper2015"]
    assert {p.parent.name for p in tables} <= {n.split("/")[0] for n in SHIPPED_BASELINES}
    for path in tables:
        table = read_results(path)
        assert table.num_rows > 0
        runs = set(table.column("run_id").to_pylist())
        assert len(runs) == 4 * 30 * 2 * 5  # the whole sweep: terrains x fleets x mergers x runs
        assert set(table.column("metric").to_pylist()) >= set(PAPER_METRICS)


@pytest.mark.parametrize(("name", "merger", "run_index"), SAMPLE)
def test_a_shipped_run_reproduces_its_scores_exactly(
    name: str, merger: str, run_index: int
) -> None:
    for path in shipped_baselines():
        _reproduces(path.parent.name, path, name, merger, run_index)


def _reproduces(family: str, path: Path, name: str, merger: str, run_index: int) -> None:
    rows = [
        r
        for r in read_results(path).to_pylist()
        if r["setup_id"] == f"{family}/{name}" and r["merger"] == merger
        and r["run_index"] == run_index
    ]  # fmt: skip
    assert rows, f"{family}/{name} {merger} run {run_index} is not in {path.name}"
    setup = default_registry().get(f"{family}/{name}")
    log = simulate(setup, merger=merger, seed=rows[0]["seed"], run_index=run_index)
    card = score_run(log, setup)
    shipped = {r["metric"]: r["value"] for r in rows}
    assert card.status == rows[0]["status"]
    for metric in PAPER_METRICS:
        assert card.metrics[metric].value == shipped[metric], metric
