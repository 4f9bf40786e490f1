"""The baselines shipped with mrscore (the full paper sweep of each family, docs/reproduction.md)
are what this version simulates: a sample of their runs is run again and must give the shipped
scores exactly."""

from __future__ import annotations

import pytest

from mrscore.leaderboard.site import SHIPPED_BASELINES, shipped_baselines
from mrscore.scoring.results import read_results
from mrscore.scoring.score import score_run
from mrscore.setups.registry import default_registry
from mrscore.sim import simulate
from mrscore.spec.scorecard import PAPER_METRICS

#: Short runs of each family, one per merger: (setup, merger, run index).
SAMPLE = (
    ("loop-n6-v1", "greedy", 0),
    ("maze-n20-v1", "probabilistic", 3),
)


def test_every_family_ships_its_baselines() -> None:
    tables = shipped_baselines()
    assert len(tables) == len(SHIPPED_BASELINES)
    for path in tables:
        table = read_results(path)
        assert table.num_rows > 0
        runs = set(table.column("run_id").to_pylist())
        assert len(runs) == 4 * 30 * 2 * 5  # the whole sweep: terrains x fleets x mergers x runs
        assert set(table.column("metric").to_pylist()) >= set(PAPER_METRICS)


@pytest.mark.parametrize("family", ["paper2015", "paper2015-testbed"])
@pytest.mark.parametrize(("name", "merger", "run_index"), SAMPLE)
def test_a_shipped_run_reproduces_its_scores_exactly(
    family: str, name: str, merger: str, run_index: int
) -> None:
    path = next(p for p in shipped_baselines() if p.parent.name == family)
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
